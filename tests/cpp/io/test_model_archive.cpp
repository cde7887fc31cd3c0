// Model archives (io/model_archive.hpp): every model comes back from its text equal, field by field
// and in what the algorithms compute, and a damaged text is refused with the field named.
#include <catch2/catch.hpp>

#include "../test_models.hpp"

using namespace flexdyn;
using flexdyn_test::random_tree;

namespace {

void require_same_model(const Model& a, const Model& b) {
  REQUIRE(a.name == b.name);
  REQUIRE(a.nq == b.nq);
  REQUIRE(a.nv == b.nv);
  REQUIRE(a.njoints == b.njoints);
  REQUIRE(a.parents == b.parents);
  REQUIRE(a.names == b.names);
  REQUIRE(a.children == b.children);
  REQUIRE(a.gravity == b.gravity);
  for (int i = 1; i < a.njoints; ++i) {
    REQUIRE(a.joints[i].type == b.joints[i].type);
    REQUIRE(a.joints[i].axis == b.joints[i].axis);
    REQUIRE(a.joints[i].idx_q == b.joints[i].idx_q);
    REQUIRE(a.placements[i].R == b.placements[i].R);
    REQUIRE(a.placements[i].p == b.placements[i].p);
    REQUIRE(a.inertias[i].mass == b.inertias[i].mass);
    REQUIRE(a.inertias[i].com == b.inertias[i].com);
    REQUIRE(a.inertias[i].I_c == b.inertias[i].I_c);
  }
  REQUIRE(a.nframes() == b.nframes());
  for (int f = 0; f < a.nframes(); ++f) {
    REQUIRE(a.frames[f].name == b.frames[f].name);
    REQUIRE(a.frames[f].parent_joint == b.frames[f].parent_joint);
    REQUIRE(a.frames[f].type == b.frames[f].type);
    REQUIRE(a.frames[f].placement.p == b.frames[f].placement.p);
  }
  REQUIRE(a.armature == b.armature);
  REQUIRE(a.damping == b.damping);
  REQUIRE(a.lower_position_limit.size() == b.lower_position_limit.size());
  REQUIRE(a.warnings == b.warnings);
}

}  // namespace

TEST_CASE("a rigid Model comes back from its archive bit for bit", "[archive]") {
  for (const bool floating : {false, true}) {
    Model m = random_tree(9, 41, floating);
    m.armature.setConstant(0.25);
    m.damping[0] = 1.0 / 3.0;
    m.warnings.push_back("a warning with spaces: and a colon");
    const Model back = model_from_archive(to_archive(m));
    require_same_model(m, back);
    REQUIRE(to_archive(back) == to_archive(m));
    // the same dynamics (exact: the same bits in, the same operations)
    Data da(m), db(back);
    std::mt19937 rng(3);
    const Eigen::VectorXd q = random_configuration(m, rng), v = Eigen::VectorXd::Random(m.nv);
    const Eigen::VectorXd a = Eigen::VectorXd::Random(m.nv);
    REQUIRE(rnea(m, da, q, v, a) == rnea(back, db, q, v, a));
    REQUIRE(back.joint_id(m.names[3]) == 3);
  }
  const Model urdf = load_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  require_same_model(urdf, model_from_archive(to_archive(urdf)));
}

TEST_CASE("compliant, small-deformation, closed-link and rigid-loop models come back from their archives",
          "[archive]") {
  const CompliantModel cm = load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  const CompliantModel cb = compliant_model_from_archive(to_archive(cm));
  require_same_model(cm.augmented, cb.augmented);
  REQUIRE(to_archive(cb) == to_archive(cm));
  const SmallDeformationModel sm(cm);
  const SmallDeformationModel sb = small_deformation_model_from_archive(to_archive(sm));
  REQUIRE(sb.nx() == sm.nx());
  SmallDeformationData d1(sm), d2(sb);
  const Eigen::VectorXd x = sm.undeformed_state(Eigen::VectorXd::LinSpaced(6, -0.5, 0.7));
  const Eigen::VectorXd xd = Eigen::VectorXd::Constant(sm.nx(), 0.1), u = Eigen::VectorXd::Constant(6, 2.0);
  REQUIRE(small_deformation_forward_dynamics<double>(sm, d1, x, xd, u) ==
          small_deformation_forward_dynamics<double>(sb, d2, x, xd, u));

  const ClosedLinkModel g = load_closed_link_urdf(FLEXDYN_MODELS_DIR "/seed_closed_link_3dof.urdf");
  const ClosedLinkModel gb = closed_link_model_from_archive(to_archive(g));
  REQUIRE(to_archive(gb) == to_archive(g));
  REQUIRE(gb.njoints() == g.njoints());
  for (int j = 0; j < g.njoints(); ++j) {
    REQUIRE(gb.joints[j].frame_ir.p == g.joints[j].frame_ir.p);
    REQUIRE(gb.joints[j].params.K_r == g.joints[j].params.K_r);
  }
  const RigidLoopModel rl(g);
  const RigidLoopModel rb = rigid_loop_model_from_archive(to_archive(rl));
  REQUIRE(rb.nq() == rl.nq());
  REQUIRE(rb.loops.size() == rl.loops.size());
}

TEST_CASE("DH robots and their compliance come back from their archives", "[archive]") {
  DhRobot r({{0.1, 0.2, 0.3, 0.4, 0.0, false}, {0.0, 0.12, 0.0, 0.0, 0.0, true}, {1.0 / 3.0, 0.0, 0.5, -1.2, 0.01, false}},
            DhConvention::Modified);
  const DhRobot rb = dh_robot_from_archive(to_archive(r));
  REQUIRE(rb.parameters() == r.parameters());
  REQUIRE(rb.rows[1].fixed);
  REQUIRE(rb.convention == DhConvention::Modified);
  DhCompliance c({Inertia(1.0, Eigen::Vector3d(0.1, 0, 0), Eigen::Matrix3d::Identity() * 0.01),
                  Inertia(), Inertia(2.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 0.02)},
                 2, 1234.5, 5000.0);
  c.payload = Inertia(0.5, Eigen::Vector3d(0, 0, 0.05), Eigen::Matrix3d::Zero());
  const DhCompliance cb = dh_compliance_from_archive(to_archive(c));
  REQUIRE(cb.axial_stiffness == c.axial_stiffness);
  REQUIRE(cb.payload.com == c.payload.com);
  REQUIRE(cb.inertias.size() == 3);
  REQUIRE(to_archive(cb) == to_archive(c));
}

TEST_CASE("a damaged archive is refused with the field it was reading", "[archive]") {
  const std::string text = to_archive(load_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf"));
  REQUIRE_THROWS_WITH(model_from_archive(text.substr(0, text.size() / 2)),
                      Catch::Contains("Model archive: expected") && Catch::Contains("truncated"));
  REQUIRE_THROWS_WITH(compliant_model_from_archive(text), Catch::Contains("holds a 'Model' archive"));
  std::string bad = text;
  bad.replace(bad.find(" 6:joint1 "), 10, " 6:joint1 x");  // the joint's type is not a number
  REQUIRE_THROWS_WITH(model_from_archive(bad), Catch::Contains("joint 1"));
  std::string other_version = text;
  other_version.replace(0, 9, "5:Model 9");
  REQUIRE_THROWS_WITH(model_from_archive(other_version), Catch::Contains("version 9"));
  REQUIRE_THROWS_WITH(model_from_archive(text + " 1"), Catch::Contains("the end"));
  REQUIRE_THROWS_AS(model_from_archive(""), ArgumentError);
}
