// URDF loading: structure, Pinocchio's conventions, and a named error for every bad input.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>

#include "test_models.hpp"

using namespace flexdyn;
using Catch::Contains;

namespace {
std::string robot(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n<link name=\"base\"/>\n" + body + "\n</robot>\n";
}
std::string joint(const std::string& name, const std::string& type, const std::string& child,
                  const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"base\"/><child link=\"" + child +
         "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>" + extra +
         "</joint>\n";
}
std::string link(const std::string& name, const std::string& mass, const std::string& inertia) {
  return "<link name=\"" + name + "\"><inertial><mass value=\"" + mass + "\"/><inertia " + inertia +
         "/></inertial></link>\n";
}
const std::string good_inertia = "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"";
}  // namespace

TEST_CASE("planar_2r.urdf loads with Pinocchio's layout", "[urdf]") {
  const Model model = load_urdf(FLEXDYN_MODELS_DIR "/planar_2r.urdf");
  CHECK(model.nq == 2);
  CHECK(model.nv == 2);
  CHECK(model.names[1] == "shoulder");
  CHECK(model.names[2] == "elbow");
  CHECK(model.inertias[1].mass == Approx(2.0));
  CHECK(model.inertias[2].mass == Approx(1.0));  // the massless tool link is merged, adds nothing
  CHECK(model.lower_position_limit[0] == Approx(-3.14159));
  CHECK(model.effort_limit[1] == Approx(50));
  CHECK(model.damping[0] == Approx(0.1));
  const int tool = model.frame_id("tool");
  CHECK(model.frames[tool].parent_joint == 2);
  CHECK(model.frames[tool].placement.p.x() == Approx(0.5));
  CHECK(model.frames[model.frame_id("tool_joint")].type == FrameType::FixedJoint);
}

TEST_CASE("continuous joints are unbounded revolute, floating base adds a free flyer", "[urdf]") {
  const std::string xml = robot(joint("c", "continuous", "l1") + link("l1", "1", good_inertia));
  const Model fixed = load_urdf_string(xml);
  CHECK(fixed.nq == 2);
  CHECK(fixed.nv == 1);
  CHECK(fixed.joints[1].type == JointType::RevoluteUnbounded);
  const Model floating = load_urdf_string(xml, true);
  CHECK(floating.nq == 9);
  CHECK(floating.nv == 7);
  CHECK(floating.names[1] == "root_joint");
}

TEST_CASE("every bad URDF raises a UrdfError naming the problem", "[urdf][errors]") {
  SECTION("missing file") {
    CHECK_THROWS_WITH(load_urdf("/no/such/robot.urdf"),
                      Contains("/no/such/robot.urdf") && Contains("cannot open"));
  }
  SECTION("malformed XML gives file and line") {
    const std::string path = std::string(FLEXDYN_TEST_DATA_DIR) + "/malformed.urdf";
    CHECK_THROWS_WITH(load_urdf(path), Contains("malformed.urdf:5") && Contains("malformed XML"));
  }
  SECTION("not a robot") {
    CHECK_THROWS_WITH(load_urdf_string("<model/>", false, "x.urdf"), Contains("x.urdf") && Contains("<robot>"));
  }
  SECTION("unknown joint type") {
    CHECK_THROWS_WITH(load_urdf_string(robot(joint("weird", "helical", "l1") + link("l1", "1", good_inertia)),
                                       false, "t.urdf"),
                      Contains("t.urdf") && Contains("weird"));
  }
  SECTION("missing inertial on a moving link") {
    CHECK_THROWS_WITH(load_urdf_string(robot(joint("j1", "revolute", "l1") + "<link name=\"l1\"/>"), false, "t.urdf"),
                      Contains("t.urdf:5") && Contains("link 'l1'") && Contains("no <inertial>") &&
                          Contains("joint 'j1'"));
  }
  SECTION("negative mass") {
    CHECK_THROWS_WITH(load_urdf_string(robot(joint("j1", "revolute", "l1") + link("l1", "-2", good_inertia)),
                                       false, "t.urdf"),
                      Contains("link 'l1'") && Contains("negative mass"));
  }
  SECTION("zero mass on a leaf link") {
    CHECK_THROWS_WITH(load_urdf_string(robot(joint("j1", "revolute", "l1") + link("l1", "0", good_inertia)),
                                       false, "t.urdf"),
                      Contains("link 'l1'") && Contains("zero mass"));
  }
  SECTION("inertia not positive semi-definite") {
    CHECK_THROWS_WITH(
        load_urdf_string(robot(joint("j1", "revolute", "l1") +
                               link("l1", "1", "ixx=\"0.1\" ixy=\"0.5\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"")),
                         false, "t.urdf"),
        Contains("link 'l1'") && Contains("positive definite"));
  }
  SECTION("inertia violating the triangle inequality") {
    CHECK_THROWS_WITH(
        load_urdf_string(robot(joint("j1", "revolute", "l1") +
                               link("l1", "1", "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.5\"")),
                         false, "t.urdf"),
        Contains("link 'l1'") && Contains("triangle inequality"));
  }
  SECTION("planar joints are not supported") {
    CHECK_THROWS_WITH(load_urdf_string(robot(joint("p", "planar", "l1") + link("l1", "1", good_inertia)),
                                       false, "t.urdf"),
                      Contains("joint 'p'") && Contains("planar"));
  }
  SECTION("zero joint axis") {
    std::string j = joint("z", "revolute", "l1");
    j.replace(j.find("0 0 1"), 5, "0 0 0");
    CHECK_THROWS_WITH(load_urdf_string(robot(j + link("l1", "1", good_inertia)), false, "t.urdf"),
                      Contains("joint 'z'") && Contains("axis"));
  }
  SECTION("a link without parent joint chain (two roots)") {
    CHECK_THROWS_WITH(load_urdf_string(robot(link("orphan", "1", good_inertia)), false, "t.urdf"),
                      Contains("t.urdf") && Contains("invalid URDF"));
  }
  SECTION("non-numeric values are not silently read as zero") {
    // l1 carries a massive child, so only the parse error itself can reject the file
    const std::string child = "<joint name=\"j2\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/>"
                              "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n" +
                              link("l2", "1", good_inertia);
    CHECK_THROWS_WITH(load_urdf_string(robot(joint("j1", "revolute", "l1") + link("l1", "abc", good_inertia) + child),
                                       false, "t.urdf"),
                      Contains("t.urdf") && Contains("l1") && Contains("inertial"));
  }
  SECTION("a massless moving link is rejected even when it carries mass") {
    const std::string child = "<joint name=\"j2\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/>"
                              "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n" +
                              link("l2", "1", good_inertia);
    CHECK_THROWS_WITH(load_urdf_string(robot(joint("j1", "revolute", "l1") + "<link name=\"l1\"/>\n" + child), false,
                                       "t.urdf"),
                      Contains("link 'l1'") && Contains("no <inertial>"));
  }
  SECTION("lower limit above upper limit") {
    std::string j = joint("j1", "revolute", "l1");
    j.replace(j.find("lower=\"-1\""), 10, "lower=\"2\" ");
    CHECK_THROWS_WITH(load_urdf_string(robot(j + link("l1", "1", good_inertia)), false, "t.urdf"),
                      Contains("joint 'j1'") && Contains("exceeds upper"));
  }
  SECTION("a directory, and a second root_joint") {
    CHECK_THROWS_WITH(load_urdf("/tmp"), Contains("/tmp: is a directory"));
    CHECK_THROWS_WITH(load_urdf_string(robot(joint("root_joint", "revolute", "l1") + link("l1", "1", good_inertia)),
                                       true, "t.urdf"),
                      Contains("t.urdf") && Contains("root_joint"));
  }
}
