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
std::string child_joint(const std::string& name, const std::string& type, const std::string& parent,
                        const std::string& child, const std::string& axis, const std::string& origin = "0 0 0") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" +
         child + "\"/><origin xyz=\"" + origin + "\"/><axis xyz=\"" + axis +
         "\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
}
const UrdfOptions strict = [] {
  UrdfOptions o;
  o.strict = true;
  return o;
}();
const UrdfOptions clamp = [] {
  UrdfOptions o;
  o.repair = InertiaRepair::Clamp;
  return o;
}();
/// Principal moments (ascending) of the rotational inertia of joint j's body.
Eigen::Vector3d moments(const Model& m, int j) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m.inertias[j].I_c).eigenvalues();
}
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
  // A floating base needs a base with inertia: with the massless <link name="base"/> of `xml`, turning
  // the base about the joint axis while l1 stands still costs no energy (singular mass matrix). The
  // robot cannot move as a free body, which is what a floating base is for: an error (issue 14).
  CHECK_THROWS_WITH(load_urdf_string(xml, true, "t.urdf"),
                    Contains("t.urdf:3: link 'base'") && Contains("free-flying joint 'root_joint' is singular") &&
                        Contains("cannot be simulated with a floating base"));
  CHECK_THROWS_WITH(load_urdf_string(xml, true, "t.urdf", strict),
                    Contains("link 'base'") && Contains("joint 'root_joint'") && Contains("singular"));
  std::string massive_base = xml;
  massive_base.replace(massive_base.find("<link name=\"base\"/>"), 19, link("base", "1", good_inertia));
  const Model floating = load_urdf_string(massive_base, true);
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
  SECTION("missing inertial on a moving link (a singular mass matrix: a warning, an error when strict)") {
    const std::string xml = robot(joint("j1", "revolute", "l1") + "<link name=\"l1\"/>");
    const Model m = load_urdf_string(xml, false, "t.urdf");
    REQUIRE(m.warnings.size() == 1);
    CHECK_THAT(m.warnings[0], Contains("t.urdf:5") && Contains("link 'l1'") && Contains("no <inertial>") &&
                                  Contains("joint 'j1'") && Contains("the mass matrix is singular about joint 'j1'"));
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict),
                      Contains("t.urdf:5") && Contains("link 'l1'") && Contains("no <inertial>") &&
                          Contains("joint 'j1'") && Contains("strict"));
  }
  SECTION("negative mass") {
    CHECK_THROWS_WITH(load_urdf_string(robot(joint("j1", "revolute", "l1") + link("l1", "-2", good_inertia)),
                                       false, "t.urdf"),
                      Contains("link 'l1'") && Contains("negative mass"));
  }
  SECTION("zero mass on a leaf link (with a rotational inertia: a warning, an error when strict)") {
    const std::string xml = robot(joint("j1", "revolute", "l1") + link("l1", "0", good_inertia));
    const Model m = load_urdf_string(xml, false, "t.urdf");
    REQUIRE(m.warnings.size() == 1);
    CHECK_THAT(m.warnings[0], Contains("link 'l1'") && Contains("zero mass"));
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict),
                      Contains("link 'l1'") && Contains("zero mass"));
  }
  SECTION("inertia not positive semi-definite on a moving link (a warning, an error when strict)") {
    // principal moments -0.4, 0.1, 0.6, but the joint turns it about z only: D = izz = 0.1 > 0, as in
    // romeo_laas_small's hips, so the mass matrix is positive definite and the algorithms handle it
    const std::string xml = robot(joint("j1", "revolute", "l1") +
                                  link("l1", "1", "ixx=\"0.1\" ixy=\"0.5\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\""));
    const Model m = load_urdf_string(xml, false, "t.urdf");
    REQUIRE(m.warnings.size() == 2);
    CHECK_THAT(m.warnings[0], Contains("t.urdf:5: link 'l1'") && Contains("not positive semi-definite") &&
                                  Contains("kept as written"));
    CHECK_THAT(m.warnings[1], Contains("link 'l1'") && Contains("the body that joint 'j1' moves") &&
                                  Contains("the mass matrix stays positive definite about joint 'j1'"));
    Data d(m);
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(1, 0.3), v = Eigen::VectorXd::Constant(1, 0.2);
    CHECK(aba(m, d, q, v, Eigen::VectorXd::Ones(1))[0] == Approx(10));  // 1 N m / 0.1 kg m^2
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict),
                      Contains("link 'l1'") && Contains("not positive semi-definite") && Contains("strict"));
  }
  SECTION("inertia violating the triangle inequality (a warning, an error when strict)") {
    const std::string xml = robot(joint("j1", "revolute", "l1") +
                                  link("l1", "1", "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.5\""));
    const Model m = load_urdf_string(xml, false, "t.urdf");
    REQUIRE(m.warnings.size() == 1);
    CHECK_THAT(m.warnings[0], Contains("link 'l1'") && Contains("triangle inequality"));
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict),
                      Contains("link 'l1'") && Contains("triangle inequality"));
  }
  SECTION("a planar joint with a zero axis") {
    const std::string p = "<joint name=\"p\" type=\"planar\"><parent link=\"base\"/><child link=\"l1\"/>"
                          "<axis xyz=\"0 0 0\"/></joint>\n";
    CHECK_THROWS_WITH(load_urdf_string(robot(p + link("l1", "1", good_inertia)), false, "t.urdf"),
                      Contains("joint 'p'") && Contains("axis"));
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
  SECTION("a massless link between two coaxial joints is singular even when it carries mass") {
    const std::string child = "<joint name=\"j2\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/>"
                              "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n" +
                              link("l2", "1", good_inertia);
    const std::string xml = robot(joint("j1", "revolute", "l1") + "<link name=\"l1\"/>\n" + child);
    const Model m = load_urdf_string(xml, false, "t.urdf");
    REQUIRE(m.warnings.size() == 1);
    CHECK_THAT(m.warnings[0], Contains("link 'l1'") && Contains("no <inertial>") &&
                                  Contains("what it carries does not make up for it") &&
                                  Contains("singular about joint 'j1'"));
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict), Contains("link 'l1'") && Contains("no <inertial>"));
    Data d(m);
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.4), v = Eigen::VectorXd::Constant(2, 0.1);
    CHECK_THROWS_WITH(aba(m, d, q, v, v), Contains("singular about joint 'j1'"));
    const Model repaired = load_urdf_string(xml, false, "t.urdf", clamp);
    const Eigen::VectorXd ddq = aba(repaired, d, q, v, v);
    CHECK(ddq.allFinite());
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

TEST_CASE("physically inconsistent inertias are warnings naming file, line, link and values", "[urdf][inertia]") {
  // ANYmal's placeholder base: 1 mg, 3e-6 kg m^2 about z only; a 1 mg antenna (TIAGo) whose
  // products of inertia make it indefinite, fixed to a massive body (which stays positive definite)
  const std::string xml =
      robot(joint("j1", "revolute", "l1") + link("l1", "2", good_inertia) +
            child_joint("antenna_joint", "fixed", "l1", "antenna", "1 0 0", "0.1 0 0") +
            link("antenna", "0.000001",
                 "ixx=\"2.371e-08\" ixy=\"6.119e-08\" ixz=\"1.179e-08\" iyy=\"2.833e-08\" iyz=\"7.74e-09\" "
                 "izz=\"3.849e-08\"") +
            child_joint("j2", "revolute", "l1", "placeholder", "0 0 1") +
            link("placeholder", "0.000001", "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"3e-6\""));
  const Model m = load_urdf_string(xml, false, "t.urdf");
  REQUIRE(m.warnings.size() == 2);
  CHECK_THAT(m.warnings[0], Contains("t.urdf:7: link 'antenna'") && Contains("not positive semi-definite") &&
                                Contains("principal moments -3.53") && Contains("kept as written"));
  CHECK_THAT(m.warnings[1], Contains("t.urdf:9: link 'placeholder'") && Contains("triangle inequality") &&
                                Contains("principal moments 0, 0, 3e-06 kg m^2"));
  CHECK(m.nv == 2);
  // the placeholder as written: D = 3e-6 about its joint axis z is positive, so the algorithms can handle it
  Data d(m);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.3), v = Eigen::VectorXd::Constant(2, 0.1);
  const Eigen::VectorXd tau = Eigen::VectorXd::Ones(2);
  const Eigen::VectorXd ddq = aba(m, d, q, v, tau);
  CHECK(ddq.allFinite());
  CHECK((rnea(m, d, q, v, ddq) - tau).norm() < 1e-9 * (1 + ddq.norm()));

  SECTION("strict refuses the first one, with the same message") {
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict),
                      Contains("t.urdf:7: link 'antenna'") && Contains("not positive semi-definite") &&
                          Contains("strict"));
    UrdfOptions strict_and_repair = strict;
    strict_and_repair.repair = InertiaRepair::Clamp;  // strict checks the file as written
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict_and_repair), Contains("link 'antenna'"));
  }
  SECTION("consistent inertias give no warning, whatever the options") {
    const std::string ok = robot(joint("j1", "revolute", "l1") + link("l1", "1", good_inertia));
    CHECK(load_urdf_string(ok).warnings.empty());
    CHECK(load_urdf_string(ok, false, "t.urdf", strict).warnings.empty());
    CHECK(load_urdf_string(ok, false, "t.urdf", clamp).inertias[1].I_c.isApprox(Eigen::Matrix3d::Identity() * 0.1));
  }
}

TEST_CASE("repair clamps the second moments: every inertia consistent and positive definite", "[urdf][inertia]") {
  SECTION("triangle inequality: the largest moment kept, the two smaller raised alike") {
    // l = (0.1, 0.1, 0.5): second moments s = (0.25, 0.25, -0.15) -> (0.25, 0.25, 2.5e-4)
    const std::string xml = robot(joint("j1", "revolute", "l1") +
                                  link("l1", "1", "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.5\""));
    const Model m = load_urdf_string(xml, false, "t.urdf", clamp);
    REQUIRE(m.warnings.size() == 1);
    CHECK_THAT(m.warnings[0], Contains("link 'l1'") && Contains("triangle inequality") &&
                                  Contains("repaired (clamp) to (principal moments 0.25025, 0.25025, 0.5 kg m^2)"));
    const Eigen::Matrix3d expected = Eigen::Vector3d(0.25025, 0.25025, 0.5).asDiagonal();
    CHECK((m.inertias[1].I_c - expected).norm() < 1e-12);
  }
  SECTION("rotated, indefinite, and the placeholder: axes, mass and centre of mass kept") {
    const std::string rotated = "<link name=\"l1\"><inertial><origin xyz=\"0.1 0.2 0.3\" rpy=\"0.3 -0.2 1.1\"/>"
                                "<mass value=\"3\"/><inertia ixx=\"0.1\" ixy=\"0.5\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" "
                                "izz=\"0.1\"/></inertial></link>\n";
    const std::string xml = robot(joint("j1", "revolute", "l1") + rotated +
                                  child_joint("j2", "prismatic", "l1", "placeholder", "0 1 0") +
                                  link("placeholder", "0.000001",
                                       "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"3e-6\""));
    const Model as_written = load_urdf_string(xml, false, "t.urdf");  // warnings: l1, placeholder, l1's body
    REQUIRE(as_written.warnings.size() >= 3);
    CHECK_THAT(as_written.warnings[0], Contains("link 'l1'") && Contains("not positive semi-definite"));
    CHECK_THAT(as_written.warnings[2], Contains("link 'l1'") && Contains("positive definite"));
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict), Contains("link 'l1'") && Contains("strict"));
    const Model m = load_urdf_string(xml, false, "t.urdf", clamp);
    REQUIRE(m.warnings.size() == 2);
    CHECK_THAT(m.warnings[0], Contains("link 'l1'") && Contains("not positive semi-definite") && Contains("repaired"));
    CHECK_THAT(m.warnings[1], Contains("link 'placeholder'") && Contains("repaired (clamp) to (principal moments 1.5015e-06, 1.5015e-06, 3e-06"));
    CHECK(m.inertias[1].mass == 3);
    CHECK((m.inertias[1].com - Eigen::Vector3d(0.1, 0.2, 0.3)).norm() < 1e-15);
    for (int j = 1; j < m.njoints; ++j) {
      const Eigen::Vector3d l = moments(m, j);
      CHECK(l[0] > 0);
      CHECK(l[0] + l[1] > l[2] * (1 + 1e-6));
    }
    // l1 as written has l = (-0.4, 0.1, 0.6): s = 0.15 - l = (0.55, 0.05, -0.45) -> (0.55, 0.05, 5.5e-4),
    // l' = sum(s') - s' = (0.05055, 0.55055, 0.6)
    const Eigen::Vector3d l = moments(m, 1);
    CHECK(l[0] == Approx(0.05055));
    CHECK(l[1] == Approx(0.55055));
    CHECK(l[2] == Approx(0.6));
    // the axis of the largest moment is kept: in the link frame of the file it is (1, 1, 0) / sqrt(2)
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
    const Eigen::Vector3d axis = R * Eigen::Vector3d(1, 1, 0).normalized();
    CHECK(axis.dot(m.inertias[1].I_c * axis) == Approx(0.6));
  }
  CHECK(inertia_repair_from_name("clamp") == InertiaRepair::Clamp);
  CHECK(inertia_repair_from_name("none") == InertiaRepair::None);
  CHECK_THROWS_WITH(inertia_repair_from_name("fix"), Contains("'fix'") && Contains("'clamp'"));
}

TEST_CASE("massless links are fine wherever the articulated inertia stays positive definite", "[urdf][inertia]") {
  // a hip of three axes through massless intermediate links (human.urdf, ANYmal), a sensor link
  // without <inertial> on a fixed joint, and a point mass away from its axis (finger_edu)
  const std::string xml =
      robot(joint("hip_z", "revolute", "virtual1") + "<link name=\"virtual1\"/>\n" +
            child_joint("hip_x", "revolute", "virtual1", "virtual2", "1 0 0") +
            "<link name=\"virtual2\"><inertial><mass value=\"0\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" "
            "iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>\n" +
            child_joint("hip_y", "revolute", "virtual2", "thigh", "0 1 0") + link("thigh", "3", good_inertia) +
            child_joint("imu_joint", "fixed", "thigh", "imu", "0 0 1") + "<link name=\"imu\"/>\n" +
            child_joint("knee", "revolute", "thigh", "shin", "0 1 0", "0 0 -0.4") +
            "<link name=\"shin\"><inertial><origin xyz=\"0 0 -0.2\"/><mass value=\"0.5\"/><inertia ixx=\"0\" "
            "ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>\n");
  const Model m = load_urdf_string(xml, false, "t.urdf", strict);
  CHECK(m.warnings.empty());
  CHECK(m.nv == 4);
  CHECK(m.inertias[1].mass == 0);
  CHECK(m.inertias[2].mass == 0);
  Data d(m);
  std::mt19937 rng(5);
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd q = random_configuration(m, rng), v = Eigen::VectorXd::Random(4);
    const Eigen::VectorXd tau = Eigen::VectorXd::Random(4);
    const Eigen::VectorXd ddq = aba(m, d, q, v, tau);
    REQUIRE(ddq.allFinite());
    CHECK((rnea(m, d, q, v, ddq) - tau).norm() < 1e-9 * (1 + ddq.norm()));
  }
}

TEST_CASE("a singular mass matrix is a warning naming the link and the joint (strict: an error, clamp regularizes)",
          "[urdf][inertia][errors]") {
  // Every algorithm but aba works on such a model; aba raises ModelError naming the joint.
  auto check_repaired = [](const Model& m, const std::vector<std::string>& joints) {
    for (const auto& j : joints) {
      const int i = m.joint_id(j);
      INFO(j);
      CHECK(m.inertias[i].mass >= 1e-3);
    }
    Data d(m);
    std::mt19937 rng(8);
    const Eigen::VectorXd q = random_configuration(m, rng), v = Eigen::VectorXd::Constant(m.nv, 0.3);
    const Eigen::VectorXd tau = Eigen::VectorXd::Constant(m.nv, 0.01);
    const Eigen::VectorXd ddq = aba(m, d, q, v, tau);
    REQUIRE(ddq.allFinite());
    CHECK((rnea(m, d, q, v, ddq) - tau).norm() < 1e-8 * (1 + tau.norm()));
  };
  SECTION("a prismatic joint moving a massless rotor") {
    const std::string xml = robot(joint("slider", "prismatic", "l1") + link("l1", "0", good_inertia));
    const Model m = load_urdf_string(xml, false, "t.urdf");
    REQUIRE(m.warnings.size() == 2);  // the link's zero mass, then the joint
    CHECK_THAT(m.warnings[0], Contains("link 'l1'") && Contains("zero mass but a rotational inertia"));
    CHECK_THAT(m.warnings[1], Contains("t.urdf:5: link 'l1'") && Contains("joint 'slider'") && Contains("singular") &&
                                  Contains("forward dynamics (aba) is undefined there") &&
                                  Contains("RNEA, CRBA, kinematics and Jacobians work"));
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict),
                      Contains("t.urdf:5: link 'l1'") && Contains("zero mass") && Contains("strict"));
    Data d(m);
    const Eigen::VectorXd z = Eigen::VectorXd::Zero(1);
    CHECK_THROWS_AS(aba(m, d, z, z, z), ModelError);
    CHECK(rnea(m, d, z, z, Eigen::VectorXd::Ones(1)).isZero());  // no mass: no force
    const Model r = load_urdf_string(xml, false, "t.urdf", clamp);
    REQUIRE(r.warnings.size() == 2);
    CHECK_THAT(r.warnings[1], Contains("joint 'slider'") && Contains("repaired (clamp)") &&
                                  Contains("solid sphere of 0.001 kg and radius 0.01 m"));
    CHECK(r.inertias[1].mass == Approx(1e-3));
    check_repaired(r, {"slider"});
  }
  SECTION("a massless hand: the wrist and every finger (Romeo), each a warning; strict names the topmost") {
    const std::string zero = "<inertial><mass value=\"0\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" "
                             "iyz=\"0\" izz=\"0\"/></inertial>";
    const std::string xml = robot(joint("arm", "revolute", "forearm") + link("forearm", "1", good_inertia) +
                                  child_joint("wrist", "revolute", "forearm", "hand", "1 0 0", "0 0 0.3") +
                                  "<link name=\"hand\">" + zero + "</link>\n" +
                                  child_joint("finger1", "revolute", "hand", "f1", "0 1 0", "0 0.1 0") +
                                  "<link name=\"f1\">" + zero + "</link>\n" +
                                  child_joint("finger2", "revolute", "hand", "f2", "0 1 0", "0 -0.1 0") +
                                  "<link name=\"f2\"/>\n");
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict),
                      Contains("t.urdf:7: link 'hand'") && Contains("has zero mass and no rotational inertia") &&
                          Contains("nor does anything it carries") && Contains("joint 'wrist'") &&
                          Contains("3 joints in all: 'finger1' 'finger2'") && Contains("strict"));
    const Model m = load_urdf_string(xml, false, "t.urdf");
    REQUIRE(m.warnings.size() == 3);
    CHECK_THAT(m.warnings[0], Contains("t.urdf:7: link 'hand'") && Contains("has zero mass and no rotational inertia") &&
                                  Contains("nor does anything it carries") &&
                                  Contains("the mass matrix is singular about joint 'wrist'; forward dynamics (aba) "
                                           "is undefined there"));
    CHECK_THAT(m.warnings[1], Contains("t.urdf:9: link 'f1'") && Contains("joint 'finger1'"));
    CHECK_THAT(m.warnings[2], Contains("t.urdf:11: link 'f2'") && Contains("has no <inertial>") &&
                                  Contains("joint 'finger2'"));
    // the model works but for aba, which names the last singular joint it meets (leaves first)
    Data d(m);
    std::mt19937 rng(2);
    const Eigen::VectorXd q = random_configuration(m, rng), v = Eigen::VectorXd::Constant(4, 0.2);
    CHECK_THROWS_WITH(aba(m, d, q, v, v), Contains("singular about joint 'finger2'"));
    const Eigen::MatrixXd M = crba(m, d, q);
    CHECK(M.allFinite());
    CHECK(M(0, 0) > 0);
    CHECK(M.bottomRightCorner<3, 3>().isZero());  // the hand moves nothing
    CHECK(rnea(m, d, q, v, v).allFinite());
    const Model r = load_urdf_string(xml, false, "t.urdf", clamp);
    REQUIRE(r.warnings.size() == 3);
    for (const auto& w : r.warnings) CHECK_THAT(w, Contains("repaired (clamp)") && Contains("aba is defined there"));
    check_repaired(r, {"wrist", "finger1", "finger2"});
  }
  SECTION("a floating base over massless links") {
    const std::string xml = robot(joint("j1", "revolute", "l1") + "<link name=\"l1\"/>");
    CHECK_THROWS_WITH(load_urdf_string(xml, true, "t.urdf", strict),
                      Contains("link 'base'") && Contains("joint 'root_joint'") && Contains("singular"));
    CHECK_THROWS_WITH(load_urdf_string(xml, true, "t.urdf"),
                      Contains("link 'base'") && Contains("free-flying joint 'root_joint' is singular"));
    check_repaired(load_urdf_string(xml, true, "t.urdf", clamp), {"root_joint", "j1"});
  }
  SECTION("a point mass on its own axis") {
    const std::string xml = robot(joint("j1", "revolute", "l1") +
                                  link("l1", "1", "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\""));
    const std::vector<std::string> w = load_urdf_string(xml, false, "t.urdf").warnings;
    REQUIRE(w.size() == 1);
    CHECK_THAT(w[0], Contains("link 'l1'") && Contains("has mass 1 kg") && Contains("carries nothing") &&
                         Contains("joint 'j1'"));
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "t.urdf", strict),
                      Contains("link 'l1'") && Contains("has mass 1 kg") && Contains("carries nothing") &&
                          Contains("joint 'j1'"));
    check_repaired(load_urdf_string(xml, false, "t.urdf", clamp), {"j1"});
  }
}
