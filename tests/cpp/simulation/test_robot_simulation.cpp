// simulate() on the exact compliant model of real robots (example-robot-data): Panda with its
// arm compliant and its fingers rigid (prismatic), Talos on a floating base. Checked against
// conservation laws: energy of the undamped robot, and the total spatial momentum of the free-floating
// robot without gravity; and the PD controller made for the compliant model drives it.
#include <catch2/catch.hpp>

#include <fstream>

#include "energy_drift.hpp"
#include "test_models.hpp"

using namespace flexdyn;

namespace {

std::string robots_dir() { return FLEXDYN_ROBOTS_DIR; }

bool have_robots() {
  if (std::ifstream(robots_dir() + "/panda_description/urdf/panda.urdf").good()) return true;
  WARN("example-robot-data not found at '" << robots_dir() << "': robot simulations skipped");
  return false;
}

/// Every revolute joint of `rigid` compliant (gear drive, no damping), the others rigid.
CompliantModel compliant_revolute_joints(const Model& rigid, double k_axial, double damping) {
  std::vector<bool> compliant(static_cast<std::size_t>(rigid.njoints), false);
  std::vector<CompliantJointParams> params(static_cast<std::size_t>(rigid.njoints));
  for (int i = 1; i < rigid.njoints; ++i) {
    const JointType t = rigid.joints[i].type;
    if (t != JointType::Revolute && t != JointType::RevoluteUnbounded) continue;
    CompliantJointParams p = CompliantJointParams::isotropic(1e6, damping, 5e4, damping);
    p.K_r += (k_axial - 5e4) * rigid.joints[i].axis * rigid.joints[i].axis.transpose();
    p.rotor_inertia = 1e-4 * Eigen::Matrix3d::Identity();
    p.gear_ratio = 50;
    p.kp = 0.2;
    p.kv = 0.02;
    compliant[i] = true;
    params[i] = p;
  }
  return CompliantModel(rigid, compliant, params);
}

/// Total spatial momentum [linear; angular about the world origin] of the augmented tree (world axes).
Vector6<double> spatial_momentum(const Model& aug, Data& d, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  forward_kinematics(aug, d, q, v);
  Vector6<double> h = Vector6<double>::Zero();
  for (int i = 1; i < aug.njoints; ++i) {
    const Vector6<double> hi = aug.inertias[i].matrix() * d.v[i];  // joint frame
    const SE3& X = d.oMi[i];
    const Eigen::Vector3d f = X.R * hi.head<3>();
    h.head<3>() += f;
    h.tail<3>() += X.R * hi.tail<3>() + X.p.cross(f);
  }
  return h;
}

}  // namespace

TEST_CASE("Panda, arm compliant and fingers rigid: simulate keeps the undamped robot's energy, PD drives it",
          "[simulation][exact][robots]") {
  if (!have_robots()) return;
  const Model panda = load_urdf(robots_dir() + "/panda_description/urdf/panda.urdf");
  const CompliantModel cm = compliant_revolute_joints(panda, 2e4, 0.0);
  int rigid_prismatic = 0;
  for (int i = 1; i < panda.njoints; ++i)
    rigid_prismatic += !cm.compliant[i] && panda.joints[i].type == JointType::Prismatic;
  REQUIRE(rigid_prismatic == 2);  // the fingers
  Eigen::VectorXd q_rigid = neutral(panda);
  q_rigid.head(7) << 0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8;
  const Eigen::VectorXd q0 = cm.undeformed_configuration(q_rigid), v0 = Eigen::VectorXd::Zero(cm.nv());
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(11, 0, 0.02);
  SimulationOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  // released from the undeformed pose under gravity with the motors off: the springs ring
  const SimulationResult r = simulate(cm, q0, v0, t, nullptr, opt);
  REQUIRE(r.q.rows() == t.size());
  const flexdyn_test::EnergyDrift e = flexdyn_test::energy_drift(cm, r);
  INFO("Panda: " << r.stats.steps << " steps, max kinetic energy " << e.kinetic << " J, energy drift " << e.drift << " J");
  CHECK(e.kinetic > 1e-3);
  CHECK(e.drift < 1e-6 * e.kinetic);
  // a PD controller made for the compliant model, with gravity feed-forward, holds the arm near q_d
  auto hold = std::make_shared<PointToPointTrajectory>(q_rigid.head(9), q_rigid.head(9), 1.0, AccelerationProfile::SecondDegree);
  CompliantModel damped = compliant_revolute_joints(panda, 2e4, 2.0);
  PDController pd(damped, hold, true);
  REQUIRE(pd.motors().size() == 9);  // 7 compliant arm joints, 2 rigid fingers
  const SimulationResult held = simulate(damped, damped.undeformed_configuration(q_rigid), v0,
                                         Eigen::VectorXd::LinSpaced(3, 0, 0.2), &pd, opt);
  Eigen::VectorXd qm, qm_dot;
  motor_angles<double>(pd.motors(), Eigen::VectorXd(held.q.bottomRows(1).transpose()),
                       Eigen::VectorXd(held.v.bottomRows(1).transpose()), qm, qm_dot);
  INFO("motor angles after 0.2 s held: max deviation " << (qm - q_rigid.head(9)).cwiseAbs().maxCoeff() << " rad");
  CHECK((qm.head(7) - q_rigid.head(7)).cwiseAbs().maxCoeff() < 0.05);
  // a controller made for another model is refused
  PDController other(cm, hold);
  CHECK_THROWS_WITH(simulate(damped, damped.undeformed_configuration(q_rigid), v0, t, &other, opt),
                    Catch::Contains("another model"));
}

TEST_CASE("Talos on a floating base, joints compliant: the free robot keeps its energy and momentum",
          "[simulation][exact][robots]") {
  if (!have_robots()) return;
  Model talos = load_urdf(robots_dir() + "/talos_data/robots/talos_reduced.urdf", true);
  talos.gravity.setZero();
  const CompliantModel cm = compliant_revolute_joints(talos, 5e3, 0.0);
  std::mt19937 rng(7);
  const Eigen::VectorXd q_rigid = random_configuration(talos, rng);
  Eigen::VectorXd v_rigid = Eigen::VectorXd::Zero(talos.nv);
  v_rigid.head<6>() << 0.3, -0.2, 0.1, 0.5, -0.4, 0.2;  // the base moves and spins
  for (int k = 6; k < talos.nv; ++k) v_rigid[k] = 0.5 * std::sin(k);
  const Eigen::VectorXd q0 = cm.undeformed_configuration(q_rigid), v0 = cm.undeformed_velocity(q_rigid, v_rigid);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(6, 0, 0.01);
  SimulationOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  const SimulationResult r = simulate(cm, q0, v0, t, nullptr, opt);
  CompliantData cd(cm);
  Data ad(cm.augmented);
  const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(cm.nu());
  const double E0 = compliant_energy(cm, cd, q0, v0, u0).total;
  const Vector6<double> h0 = spatial_momentum(cm.augmented, ad, q0, v0);
  double drift = 0, elastic = 0, dh = 0;
  for (int k = 0; k < t.size(); ++k) {
    const Eigen::VectorXd q = r.q.row(k).transpose(), v = r.v.row(k).transpose();
    const CompliantEnergy e = compliant_energy(cm, cd, q, v, u0);
    drift = std::max(drift, std::abs(e.total - E0));
    elastic = std::max(elastic, e.elastic);
    dh = std::max(dh, (spatial_momentum(cm.augmented, ad, q, v) - h0).cwiseAbs().maxCoeff());
  }
  INFO("Talos: nq " << cm.nq() << ", " << r.stats.steps << " steps; energy " << E0 << " J, drift " << drift
                    << " J; spring energy up to " << elastic << " J; momentum " << h0.transpose() << ", drift " << dh);
  CHECK(elastic > 1e-6);  // the joints deform: the check is not trivial
  CHECK(drift < 1e-6 * E0);
  CHECK(dh < 1e-6 * h0.cwiseAbs().maxCoeff());
  // the base moved: a floating base in the exact model
  CHECK((r.q.row(t.size() - 1).head<3>() - r.q.row(0).head<3>()).norm() > 1e-3);
}
