// Inputs found by fuzzing the loaders (issue 14): long chains, deep XML, tiny masses, huge axes,
// floating bases without mass, massless compliant links. Each reproduces what once crashed or
// gave a NaN, and asserts the error or the finite result instead.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "test_models.hpp"

using namespace flexdyn;
using Catch::Contains;

namespace {

// Under the sanitizers (about 50 times slower on these loaders) the long chains are shorter, still
// past the 14,000 links at which the recursive walk overflowed the (there larger-framed) stack.
// (The sanitizers' allocator copies on every realloc, so growing the model's per-coordinate vectors,
// in place for large blocks with glibc's, costs O(n^2) there.)
#if defined(__SANITIZE_ADDRESS__)
constexpr int kLongChain = 20000, kLongCompliantChain = 3000, kManyJoints = 20000;
#else
constexpr int kLongChain = 100000, kLongCompliantChain = 20000, kManyJoints = 200000;
#endif

const char* kInertial =
    "<inertial><origin xyz=\"0.05 0 0\"/><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" "
    "iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>";

/// A serial chain of n revolute links ("l0" the base), alternating axes, as one URDF string.
std::string chain_urdf(int n, const std::string& compliance = "") {
  std::ostringstream os;
  os << "<robot name=\"chain\">\n<link name=\"l0\"/>\n";
  for (int i = 1; i <= n; ++i) {
    os << "<link name=\"l" << i << "\">" << kInertial << "</link>\n"
       << "<joint name=\"j" << i << "\" type=\"revolute\"><parent link=\"l" << i - 1 << "\"/><child link=\"l" << i
       << "\"/><origin xyz=\"0.1 0 0\"/><axis xyz=\"" << (i % 2 ? "0 0 1" : "0 1 0")
       << "\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/>" << compliance << "</joint>\n";
  }
  os << "</robot>\n";
  return os.str();
}

std::string one_link(const std::string& link_body, const std::string& axis = "0 0 1") {
  return "<robot name=\"r\">\n<link name=\"base\"/>\n<link name=\"l1\">" + link_body +
         "</link>\n<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/><axis xyz=\"" + axis +
         "\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n</robot>\n";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("a 100000-link serial chain (20000 under the sanitizers) loads without recursion and its dynamics run", "[urdf][hardening]") {
  const int n = kLongChain;  // 14000 links overflowed the stack of the recursive tree walk
  const Model m = load_urdf_string(chain_urdf(n), false, "chain.urdf");
  REQUIRE(m.nv == n);
  CHECK(m.nv_subtree(1) == n);
  CHECK(m.nv_subtree(n) == 1);
  CHECK(m.parents[n] == n - 1);
  Data d(m);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(n), v = Eigen::VectorXd::Zero(n);  // straight along x
  const Eigen::VectorXd tau = rnea(m, d, q, v, Eigen::VectorXd::Zero(n));
  CHECK(tau.allFinite());
  // the last joint holds one link against gravity about a y or z axis; the first holds them all
  CHECK(std::abs(tau[0]) < 1e-6 * std::abs(tau[1]) + 1e-9);  // joint 1 turns about z: gravity does no work
  CHECK(std::abs(tau[1]) > 1e3);
}

TEST_CASE("long chains load with the compliant and closed-link loaders too", "[urdf][hardening]") {
  const std::string comp =
      "<flexdyn:compliance><translational stiffness=\"1e7\"/><rotational stiffness=\"1e5\"/>"
      "<actuator drive=\"gear\" gear_ratio=\"10\" rotor_inertia=\"1e-4\"/></flexdyn:compliance>";
  const int n = kLongCompliantChain;
  const CompliantModel cm = load_compliant_urdf_string(chain_urdf(n, comp), false, "chain.urdf");
  CHECK(cm.rigid.nv == n);
  CHECK(cm.augmented.njoints == 1 + 2 * n);
  const ClosedLinkModel g = load_closed_link_urdf_string(chain_urdf(n, comp), "chain.urdf");
  CHECK(g.nlinks() == n);
}

TEST_CASE("a failing 100000-link chain (20000 under the sanitizers) is refused without overflowing the stack", "[urdf][hardening]") {
  // urdfdom builds the whole tree before it finds the second root: its links own their children,
  // so freeing the tree from the root used to recurse once per link
  std::string xml = chain_urdf(kLongChain);
  xml.insert(xml.rfind("</robot>"), "<link name=\"stray\"/>\n");
  CHECK_THROWS_AS(load_urdf_string(xml, false, "chain.urdf"), UrdfError);
}

TEST_CASE("XML nested deeper than the limit is refused before parsing, with its line", "[urdf][hardening]") {
  for (const int depth : {40000, 400000}) {  // 40000 levels crashed TinyXML's recursive parser
    std::string xml = "<robot name=\"r\">\n<link name=\"base\"/>\n";
    for (int k = 0; k < depth; ++k) xml += "<x>";
    for (int k = 0; k < depth; ++k) xml += "</x>";
    xml += "\n</robot>\n";
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "deep.urdf"),
                      Contains("deep.urdf:3: XML elements nested deeper than 100 levels"));
    CHECK_THROWS_AS(load_compliant_urdf_string(xml, false, "deep.urdf"), UrdfError);
    CHECK_THROWS_AS(load_closed_link_urdf_string(xml, "deep.urdf"), UrdfError);
  }
  // comments, CDATA, processing instructions, quoted '>' and empty elements do not count as depth
  std::string xml = one_link(kInertial);
  std::string padding = "<!-- <a><b><c> -->";
  for (int k = 0; k < 200; ++k) padding += "<y a=\">\"/><![CDATA[<z>]]><?pi <w>?>";
  xml.insert(xml.find("<link name=\"base\"/>"), padding);
  CHECK_NOTHROW(load_urdf_string(xml, false, "padded.urdf"));
  std::string ok = one_link(kInertial);
  std::string nest;
  for (int k = 0; k < 90; ++k) nest += "<x>";
  for (int k = 0; k < 90; ++k) nest += "</x>";
  ok.insert(ok.find("</robot>"), nest);
  CHECK_NOTHROW(load_urdf_string(ok, false, "ninety.urdf"));  // 91 levels: within the limit
}

TEST_CASE("masses and inertias too small to invert are refused, never a NaN", "[urdf][hardening]") {
  for (const char* mass : {"1e-310", "4e-320", "1e-40"}) {
    const std::string xml = one_link(std::string("<inertial><mass value=\"") + mass +
                                     "\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>"
                                     "</inertial>");
    CHECK_THROWS_WITH(load_urdf_string(xml, false, "tiny.urdf"), Contains("tiny.urdf") && Contains("below 1e-30"));
  }
  const std::string tiny_I = one_link(
      "<inertial><origin xyz=\"0.1 0 0\"/><mass value=\"1\"/><inertia ixx=\"1e-310\" ixy=\"0\" ixz=\"0\" "
      "iyy=\"1e-310\" iyz=\"0\" izz=\"1e-310\"/></inertial>");
  {  // a tiny rotational inertia next to a mass is harmless (iCub has 2.4e-35 kg m^2): finite results
    const Model m = load_urdf_string(tiny_I, false, "tiny.urdf");
    Data d(m);
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(1, 0.3), v = Eigen::VectorXd::Constant(1, 2.0);
    CHECK(rnea(m, d, q, v, v).allFinite());
    CHECK(aba(m, d, q, v, v).allFinite());
  }
  // the sum of two bodies divides by the total mass: with subnormal masses 1/m overflowed to inf
  const Inertia a(1e-310, Eigen::Vector3d(1, 0, 0), Eigen::Matrix3d::Zero());
  const Inertia b(1e-310, Eigen::Vector3d(0, 1, 0), Eigen::Matrix3d::Zero());
  const Inertia s = a + b;
  CHECK(s.com.isApprox(Eigen::Vector3d(0.5, 0.5, 0)));
  CHECK(s.I_c.allFinite());
  CHECK(s.I_c(2, 2) == Approx(1e-310));  // (m1 m2 / m) |d|^2 = 0.5e-310 * 2
  // closed-link models invert I_c
  ClosedLinkModel g;
  CHECK_THROWS_WITH(g.add_link("l", 1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 1e-310),
                    Contains("link 'l'") && Contains("invertible"));
  CHECK_THROWS_WITH(g.add_link("m", 1e-310, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()),
                    Contains("link 'm'") && Contains("mass must be positive"));
}

TEST_CASE("a joint axis of any finite magnitude keeps its direction", "[urdf][hardening]") {
  for (const char* axis : {"0 -1e200 0", "0 -1e-300 0", "0 -1.7e308 0"}) {
    const Model m = load_urdf_string(one_link(kInertial, axis), false, "axis.urdf");
    CHECK(m.joints[1].axis.isApprox(Eigen::Vector3d(0, -1, 0)));
  }
  CHECK_THROWS_WITH(load_urdf_string(one_link(kInertial, "0 0 0"), false, "axis.urdf"), Contains("joint axis is zero"));
  Eigen::Vector3d u;
  CHECK_FALSE(unit_direction(Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0), u));
  // the loop joints of closed-link models
  std::string four_bar = read_file(FLEXDYN_MODELS_DIR "/four_bar.urdf");
  const std::string loop_axis = "<axis xyz=\"0 -1 0\"/>\n    <flexdyn:compliance>\n      <translational";
  const auto at = four_bar.find(loop_axis);
  REQUIRE(at != std::string::npos);
  four_bar.replace(at, std::string("<axis xyz=\"0 -1 0\"/>").size(), "<axis xyz=\"0 -1e200 0\"/>");
  const ClosedLinkModel g = load_closed_link_urdf_string(four_bar, "four_bar.urdf");
  CHECK(g.joints.back().axis.isApprox(Eigen::Vector3d(0, -1, 0)));
}

TEST_CASE("a floating base whose root link cannot move as a free body is refused at load", "[urdf][hardening]") {
  for (const char* model : {"planar_2r", "seed_elbow_6dof", "parallel_3dof", "seed_closed_link_3dof"}) {
    const std::string path = std::string(FLEXDYN_MODELS_DIR "/") + model + ".urdf";
    CHECK_THROWS_WITH(load_urdf(path, true), Contains(path) && Contains("free-flying joint 'root_joint'") &&
                                                 Contains("give the root link an <inertial>"));
    CHECK_NOTHROW(load_urdf(path, false));
  }
  UrdfOptions clamp;
  clamp.repair = InertiaRepair::Clamp;
  const Model m = load_urdf(FLEXDYN_MODELS_DIR "/planar_2r.urdf", true, clamp);
  Data d(m);
  const Eigen::VectorXd q = neutral(m), v = Eigen::VectorXd::Zero(m.nv);
  CHECK(aba(m, d, q, v, Eigen::VectorXd::Zero(m.nv)).allFinite());
  // a root link with mass makes the free flyer regular: accepted
  std::string heavy_root = one_link(kInertial);
  const std::string base = "<link name=\"base\"/>";
  heavy_root.replace(heavy_root.find(base), base.size(), std::string("<link name=\"base\">") + kInertial + "</link>");
  CHECK_NOTHROW(load_urdf_string(heavy_root, true, "r.urdf"));
}

TEST_CASE("a compliant joint whose link has no mass is refused at load", "[urdf][compliant][hardening]") {
  const std::string comp =
      "<flexdyn:compliance><translational stiffness=\"1e7\"/><rotational stiffness=\"1e5\"/>"
      "<actuator drive=\"gear\" gear_ratio=\"10\" rotor_inertia=\"1e-4\"/></flexdyn:compliance>";
  // l1 has no mass, l2 below it has: the rigid loader accepts it (the mass matrix is regular) ...
  std::string xml = chain_urdf(2, comp);
  const std::string l1 = std::string("<link name=\"l1\">") + kInertial + "</link>";
  xml.replace(xml.find(l1), l1.size(), "<link name=\"l1\"/>");
  const Model rigid = load_urdf_string(xml, false, "r.urdf");
  CHECK(rigid.warnings.empty());
  // ... but with compliance l1 is a free body held by springs: singular
  CHECK_THROWS_WITH(load_compliant_urdf_string(xml, false, "r.urdf"),
                    Contains("r.urdf") && Contains("joint 'j1' is compliant") && Contains("free body"));
  CHECK_NOTHROW(load_compliant_urdf_string(chain_urdf(2, comp), false, "r.urdf"));
}

TEST_CASE("building a model joint by joint costs O(1) per joint", "[model][hardening]") {
  // supports (O(n^2) memory), the ancestors' nv_subtree and the name search were O(n) per joint
  Model m;
  const int n = kManyJoints;
  for (int i = 1; i <= n; ++i)
    m.add_joint(i - 1, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()), SE3(),
                "j" + std::to_string(i));
  CHECK(m.nv_subtree(1) == n);
  CHECK(m.nv_subtree(0) == n);
  CHECK(m.support(3) == std::vector<int>{0, 1, 2, 3});
  CHECK(m.joint_id("j" + std::to_string(n - 7)) == n - 7);
  const auto revolute = JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ());
  CHECK_NOTHROW(m.add_joint(5, revolute, SE3(), "branch"));  // 5 is an ancestor of the last joint
  CHECK(m.nv_subtree(6) == n - 5);                            // the chain below 5 is complete
  CHECK(m.nv_subtree(5) == n - 3);
  CHECK_THROWS_WITH(m.add_joint(7, revolute, SE3(), "late"), Contains("depth-first order"));
  CHECK_THROWS_AS(m.joint_id("nope"), ArgumentError);
}

// Found by the long fuzz runs (issue 14): bytes that are not UTF-8, gear ratios and rotor inertias
// too small to invert, inertias aba refuses as round-off although the loader said nothing, and
// bodies the compliant model frees that the rigid model does not.

namespace {

const char* kCompliance =
    "<flexdyn:compliance><translational stiffness=\"1e7\"/><rotational stiffness=\"1e5\"/>"
    "<actuator drive=\"gear\" gear_ratio=\"10\" rotor_inertia=\"1e-4\"/></flexdyn:compliance>";

std::string replaced(std::string s, const std::string& what, const std::string& by) {
  const auto at = s.find(what);
  REQUIRE(at != std::string::npos);
  return s.replace(at, what.size(), by);
}

}  // namespace

TEST_CASE("names and values that are not UTF-8 are refused with their line, UTF-8 names load", "[urdf][hardening]") {
  // a non-ASCII byte that is not UTF-8 reached Python as a UnicodeDecodeError from the names or warnings
  const std::string xml = one_link(kInertial);
  for (const char* bad : {"l\xa0\xa1", "l\xc0\xaf", "l\xed\xa0\x80", "l\xe2\x82", "l\xf4\x90\x80\x80"})
    CHECK_THROWS_WITH(load_urdf_string(replaced(xml, "<link name=\"l1\">", std::string("<link name=\"") + bad + "\">"),
                                       false, "bad.urdf"),
                      Contains(std::string("bad.urdf:3: attribute 'name' of <link> \"") + bad + "\" is not valid UTF-8 (byte 0x") &&
                          Contains("at offset 1 of it)"));
  CHECK_THROWS_WITH(load_urdf_string(replaced(xml, "<axis xyz", "<axis \xff=\"1\" xyz"), false, "bad.urdf"),
                    Contains("bad.urdf:4: an attribute name of <axis> \"\xff\" is not valid UTF-8 (byte 0xff at offset 0"));
  for (const char* good : {"Gelenk_\xc3\xbc", "\xe9\x96\xa2\xe7\xaf\x80", "\xf0\x9f\xa4\x96"}) {
    const Model m = load_urdf_string(replaced(xml, "joint name=\"j1\"", std::string("joint name=\"") + good + "\""),
                                     false, "good.urdf");
    CHECK(m.names[1] == good);
  }
}

TEST_CASE("gear ratios and rotor inertias too small to invert, and motor constants too large, are refused", "[urdf][compliant][hardening]") {
  const std::string xml = chain_urdf(2, kCompliance);
  CHECK_THROWS_WITH(load_compliant_urdf_string(replaced(xml, "gear_ratio=\"10\"", "gear_ratio=\"1e-310\""), false, "g.urdf"),
                    Contains("g.urdf") && Contains("joint 'j1': gear ratio 1e-310 is below 1e-09 ("));
  CHECK_THROWS_WITH(
      load_compliant_urdf_string(replaced(xml, "rotor_inertia=\"1e-4\"", "rotor_inertia=\"5e-324\""), false, "g.urdf"),
      Contains("joint 'j1': rotor inertia's smallest principal moment") && Contains("below 1e-30 kg m^2"));
  CompliantJointParams p = CompliantJointParams::isotropic(1e7, 0, 1e5, 0);
  p.rotor_inertia = Eigen::Matrix3d::Identity() * 1e-4;
  p.gear_ratio = 1e-9;
  CHECK_NOTHROW(p.validate("j"));
  p.gear_ratio = 0.9e-9;
  CHECK_THROWS_WITH(p.validate("j"), Contains("gear ratio"));
  // a motor constant of 1e308 made the motor torque, and the accelerations, overflow
  CHECK_THROWS_WITH(load_compliant_urdf_string(replaced(xml, "rotor_inertia=\"1e-4\"", "rotor_inertia=\"1e-4\" motor_constant=\"-1e308\""),
                                               false, "g.urdf"),
                    Contains("joint 'j1': motor constant -1e+308 N m exceeds 1e+15 N m in magnitude"));
  CHECK_NOTHROW(load_compliant_urdf_string(replaced(xml, "rotor_inertia=\"1e-4\"", "rotor_inertia=\"1e-4\" motor_constant=\"-3\""),
                                           false, "g.urdf"));
}

TEST_CASE("an inertia aba cannot resolve is warned about by the loader, and aba refuses it as it said", "[urdf][hardening]") {
  // a thin rod about its own axis: 1e-30 against 5e-3 kg m^2 about the others. The loader compared D
  // with the composite inertia about the axis (equal) and said nothing; aba compares it with the
  // size of I^A (1e-28 of it) and refused.
  const auto rod = [](const char* izz) {
    return one_link(std::string("<inertial><mass value=\"1\"/><inertia ixx=\"5e-3\" ixy=\"0\" ixz=\"0\" iyy=\"5e-3\" "
                                "iyz=\"0\" izz=\"") + izz + "\"/></inertial>");
  };
  const Model m = load_urdf_string(rod("1e-30"), false, "rod.urdf");
  REQUIRE(m.warnings.size() == 1);
  CHECK_THAT(m.warnings[0], Contains("rod.urdf:3: link 'l1'") && Contains("nearly zero (D = 1e-30 against a size of 0.01") &&
                                Contains("singular about joint 'j1' to round-off") &&
                                Contains("forward dynamics (aba) is undefined there"));
  Data d(m);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(1, 0.3), v = Eigen::VectorXd::Constant(1, 2.0);
  CHECK_THROWS_WITH(aba(m, d, q, v, v), Contains("singular about joint 'j1'"));
  UrdfOptions strict;
  strict.strict = true;
  CHECK_THROWS_WITH(load_urdf_string(rod("1e-30"), false, "rod.urdf", strict), Contains("to round-off"));
  UrdfOptions clamp;
  clamp.repair = InertiaRepair::Clamp;
  const Model repaired = load_urdf_string(rod("1e-30"), false, "rod.urdf", clamp);
  Data dr(repaired);
  CHECK(aba(repaired, dr, q, v, v).allFinite());
  // a thin rod that double precision resolves (1e-7 of the size): no warning, finite accelerations
  const Model thin = load_urdf_string(rod("1e-9"), false, "rod.urdf");
  CHECK(thin.warnings.empty());
  Data dt(thin);
  CHECK(aba(thin, dt, q, v, v)[0] == Approx(2.0 / 1e-9));
  // an inertia too small for its reciprocal (at the joint, so D is the link's own 2e-308)
  const Model tiny = load_urdf_string(
      one_link("<inertial><mass value=\"0.015\"/><inertia ixx=\"2e-308\" ixy=\"0\" ixz=\"0\" iyy=\"2e-308\" iyz=\"0\" "
               "izz=\"2e-308\"/></inertial>"),
      false, "tiny.urdf");
  REQUIRE(tiny.warnings.size() == 1);
  CHECK_THAT(tiny.warnings[0], Contains("tiny (D = 2e-308, below 1e-30"));
  Data dn(tiny);
  CHECK_THROWS_WITH(aba(tiny, dn, q, v, v), Contains("is below 1e-30"));
}

TEST_CASE("bodies that compliance frees must be able to move as free bodies", "[urdf][compliant][hardening]") {
  // a link of 2e-308 kg m^2 held by springs: its accelerations overflowed to inf
  const std::string light = replaced(
      chain_urdf(2, kCompliance), std::string("<link name=\"l2\">") + kInertial,
      "<link name=\"l2\"><inertial><mass value=\"0.015\"/><inertia ixx=\"2e-308\" ixy=\"0\" ixz=\"0\" iyy=\"2e-308\" "
      "iyz=\"0\" izz=\"2e-308\"/></inertial>");
  CHECK_THROWS_WITH(load_compliant_urdf_string(light, false, "c.urdf"),
                    Contains("joint 'j2' is compliant") && Contains("tiny or nearly singular inertia (a pivot of 2e-308"));
  // j1 rigid over a massless l1, j2 compliant and passive (no rotor on l1): the rigid model is
  // regular (l2 moves with j1), the compliant one is not (l2 is a free body, which passes j1 no inertia)
  const std::string passive =
      "<flexdyn:compliance><translational stiffness=\"1e7\"/><rotational stiffness=\"1e5\"/>"
      "<actuator drive=\"passive\"/></flexdyn:compliance>";
  std::string xml = chain_urdf(2, passive);
  xml = replaced(xml, std::string("<link name=\"l1\">") + kInertial + "</link>", "<link name=\"l1\"/>");
  xml = replaced(xml, passive, "");  // the first joint's compliance
  CHECK(load_urdf_string(xml, false, "c.urdf").warnings.empty());
  CHECK_THROWS_WITH(load_compliant_urdf_string(xml, false, "c.urdf"),
                    Contains("rigid joint 'j1' moves a body (mass 0 kg") && Contains("free bodies of their links"));
  // a floating base whose root link is a point mass: regular with the arm attached (the rigid
  // model), a free body without rotational inertia once the joints are compliant
  const std::string point_root =
      replaced(chain_urdf(2, kCompliance), "<link name=\"l0\"/>",
               "<link name=\"l0\"><inertial><mass value=\"1\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" "
               "iyz=\"0\" izz=\"0\"/></inertial></link>");
  CHECK_NOTHROW(load_urdf_string(point_root, true, "c.urdf"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(point_root, true, "c.urdf"),
                    Contains("the floating base (joint 'root_joint')") && Contains("singular"));
}
