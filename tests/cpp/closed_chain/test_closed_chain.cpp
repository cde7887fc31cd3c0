// Closed kinematic chains: the joint graph and its URDF extension, rigid loop
// closure (assembly against the four-bar's closed form, constrained dynamics,
// parallel inverse dynamics, projection) and the compliant closed-link dynamics
// of seed ch. 9 (energy conservation, convergence to the rigid loop).
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>

#include <cmath>
#include <random>

using namespace flexdyn;

namespace {

const std::string kModels = FLEXDYN_MODELS_DIR;
// the URDF four-bar's convergence run: its horizon and CVODE's tolerances
constexpr double T_END = 0.1, RTOL = 1e-9, ATOL = 1e-12;

struct FourBar {
  double a = 0.1, b = 0.35, c = 0.3, d = 0.4;  // crank, coupler, rocker, ground
};

CompliantJointParams joint_params(double k_t, double c_t, double k_r, double c_r, DriveType drive) {
  CompliantJointParams p = CompliantJointParams::isotropic(k_t, c_t, k_r, c_r);
  p.drive = drive;
  if (drive == DriveType::Gear) {
    p.gear_ratio = 10;
    p.rotor_inertia = 1e-4 * Eigen::Matrix3d::Identity();
  }
  return p;
}

/// A planar four-bar in the x-z plane (axes -y), links along x at zero angles; the crank is
/// `crank_drive`, the others passive; joint 3 (coupler-rocker) closes the loop.
ClosedLinkModel four_bar(const FourBar& g, double k_t = 1e7, double c_t = 100, double k_r = 1e5, double c_r = 1,
                         DriveType crank_drive = DriveType::Gear) {
  ClosedLinkModel m;
  m.name = "four_bar";
  const Eigen::Vector3d axis(0, -1, 0);
  auto rod = [](double mass, double len) {
    return Eigen::Vector3d(1e-4, mass * len * len / 12, mass * len * len / 12).asDiagonal().toDenseMatrix();
  };
  const int crank = m.add_link("crank", 0.5, Eigen::Vector3d(g.a / 2, 0, 0), rod(0.5, g.a));
  const int coupler = m.add_link("coupler", 1.0, Eigen::Vector3d(g.b / 2, 0, 0), rod(1.0, g.b));
  const int rocker = m.add_link("rocker", 0.8, Eigen::Vector3d(g.c / 2, 0, 0), rod(0.8, g.c));
  const SE3 I;
  auto at = [](double x) { return SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, 0, 0)); };
  m.add_joint("crank", 0, crank, I, I, joint_params(k_t, c_t, k_r, c_r, crank_drive), axis);
  m.add_joint("crank_coupler", crank, coupler, at(g.a), I, joint_params(k_t, c_t, k_r, c_r, DriveType::Passive), axis);
  m.add_joint("rocker", 0, rocker, at(g.d), I, joint_params(k_t, c_t, k_r, c_r, DriveType::Passive), axis);
  m.add_joint("coupler_rocker", rocker, coupler, at(g.c), at(g.b), joint_params(k_t, c_t, k_r, c_r, DriveType::Passive),
              axis);
  m.add_frame("coupler_point", coupler, at(g.b / 2));
  return m;
}

/// Closed form: rocker angle theta4 for crank angle theta2 (absolute angles in the x-z plane),
/// branch +1 / -1; the coupler's absolute angle theta3.
void four_bar_closed_form(const FourBar& g, double th2, int branch, double& th3, double& th4) {
  const Eigen::Vector2d B(g.a * std::cos(th2), g.a * std::sin(th2)), D(g.d, 0);
  const Eigen::Vector2d e = B - D;
  const double r = e.norm();
  // C = D + c (cos th4, sin th4) with |C - B| = b: angle at D between DB and DC
  const double cos_gamma = (g.c * g.c + r * r - g.b * g.b) / (2 * g.c * r);
  const double gamma = std::acos(std::max(-1.0, std::min(1.0, cos_gamma)));
  th4 = std::atan2(e.y(), e.x()) + branch * gamma;
  const Eigen::Vector2d C = D + g.c * Eigen::Vector2d(std::cos(th4), std::sin(th4));
  th3 = std::atan2(C.y() - B.y(), C.x() - B.x());
}

double wrap(double x) { return std::atan2(std::sin(x), std::cos(x)); }

/// The four-bar assembled at crank angle th2 on branch +1 (tree order: crank, coupler, rocker).
Eigen::VectorXd assembled_four_bar(const FourBar& g, const RigidLoopModel& rm, RigidLoopData& d, double th2) {
  double th3, th4;
  four_bar_closed_form(g, th2, +1, th3, th4);
  Eigen::VectorXd q0(3);
  q0 << th2, th3 - th2, th4;
  return assemble(rm, d, q0).q;
}

/// max |phi| over the outputs of a rigid-loop simulation.
double constraint_error(const RigidLoopModel& rm, RigidLoopData& d, const SimulationResult& r) {
  double e = 0;
  for (Eigen::Index k = 0; k < r.q.rows(); ++k) e = std::max(e, loop_residual(rm, d, r.q.row(k).transpose()).cwiseAbs().maxCoeff());
  return e;
}

}  // namespace

TEST_CASE("closed-chain URDF: the seed's 3-DOF arm has Table 9.3's joint sets", "[closed][urdf]") {
  const ClosedLinkModel m = load_closed_link_urdf(kModels + "/seed_closed_link_3dof.urdf");
  REQUIRE(m.nlinks() == 5);
  REQUIRE(m.njoints() == 6);
  CHECK(m.nrotors == 3);
  CHECK(m.ninputs == 3);
  auto names = [&](const std::vector<int>& js) {
    std::vector<std::string> r;
    for (int j : js) r.push_back(m.joints[j].name);
    std::sort(r.begin(), r.end());
    return r;
  };
  using V = std::vector<std::string>;
  const int l1 = m.link_index("link1"), l2 = m.link_index("link2"), l3 = m.link_index("link3"),
            l4 = m.link_index("link4"), l5 = m.link_index("link5");
  CHECK(names(m.plus[l1]) == V{"joint2", "joint3"});
  CHECK(names(m.minus[l1]) == V{"joint1"});
  CHECK(names(m.plus[l2]) == V{"joint5"});
  CHECK(names(m.minus[l2]) == V{"joint2"});
  CHECK(names(m.plus[l3]) == V{"joint4"});
  CHECK(names(m.minus[l3]) == V{"joint3"});
  CHECK(names(m.plus[l4]) == V{"joint6"});
  CHECK(names(m.minus[l4]) == V{"joint4"});
  CHECK(names(m.plus[l5]).empty());
  CHECK(names(m.minus[l5]) == V{"joint5", "joint6"});
  // the rigid model: joints 1-3 actuated tree joints, joint 6 closes the loop, which is closed at q = 0
  const RigidLoopModel rm(m);
  REQUIRE(rm.loops.size() == 1);
  CHECK(rm.loops[0].name == "joint6");
  CHECK(rm.actuated.size() == 3);
  RigidLoopData d(rm);
  CHECK(loop_residual(rm, d, Eigen::VectorXd::Zero(rm.nv())).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("closed-chain URDF and graph errors name the joint, link and line", "[closed][urdf][errors]") {
  const std::string text = read_urdf_file(kModels + "/four_bar.urdf");
  std::string bad = text;
  bad.replace(bad.find("<parent link=\"rocker_link\"/>"), 28, "<parent link=\"rocker_lnk\"/> ");
  try {
    load_closed_link_urdf_string(bad, "bad.urdf");
    FAIL("expected UrdfError");
  } catch (const UrdfError& e) {
    const std::string msg = e.what();
    CHECK(msg.find("bad.urdf:") != std::string::npos);
    CHECK(msg.find("coupler_rocker") != std::string::npos);
    CHECK(msg.find("rocker_lnk") != std::string::npos);
  }
  std::string no_comp = text;
  const auto s = no_comp.find("<flexdyn:compliance>"), e = no_comp.find("</flexdyn:compliance>") + 21;
  no_comp.erase(s, e - s);
  CHECK_THROWS_WITH(load_closed_link_urdf_string(no_comp, "x.urdf"),
                    Catch::Contains("joint 'crank'") && Catch::Contains("flexdyn:compliance"));
  ClosedLinkModel m;
  CHECK_THROWS_WITH(m.add_link("l", -1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()),
                    Catch::Contains("link 'l'") && Catch::Contains("mass"));
  CHECK_THROWS_WITH(m.add_link("l", 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 5).asDiagonal().toDenseMatrix()),
                    Catch::Contains("triangle"));
  const int l = m.add_link("l", 1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  CHECK_THROWS_WITH(m.add_joint("j", 0, 7, SE3(), SE3(), joint_params(1, 0, 1, 0, DriveType::Passive)),
                    Catch::Contains("joint 'j'") && Catch::Contains("out of range"));
  m.add_link("floating", 1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  m.add_joint("j", 0, l, SE3(), SE3(), joint_params(1, 0, 1, 0, DriveType::Passive));
  CHECK_THROWS_WITH(m.validate(), Catch::Contains("'floating'") && Catch::Contains("not connected"));
}

TEST_CASE("four-bar assembly equals the closed form over the full crank range, both branches", "[closed][assembly]") {
  const FourBar g;
  const RigidLoopModel rm(four_bar(g));
  RigidLoopData d(rm);
  REQUIRE(rm.nv() == 3);
  const int crank = rm.dof(0), coupler = rm.dof(1), rocker = rm.dof(2);
  double worst = 0;
  for (int branch : {+1, -1}) {
    for (int k = 0; k < 36; ++k) {
      const double th2 = 2 * M_PI * k / 36;
      double th3, th4;
      four_bar_closed_form(g, th2, branch, th3, th4);
      Eigen::VectorXd q0(3);
      q0[crank] = th2;
      q0[coupler] = th3 - th2 + 0.05;  // a guess near the branch
      q0[rocker] = th4 - 0.05;
      const AssemblyResult r = assemble(rm, d, q0);
      CHECK(r.q[crank] == th2);  // the actuated joint is held
      worst = std::max({worst, std::abs(wrap(r.q[coupler] - (th3 - th2))), std::abs(wrap(r.q[rocker] - th4))});
    }
  }
  CHECK(worst < 1e-9);
  // the two branches are different configurations
  double a3, a4, b3, b4;
  four_bar_closed_form(g, 0.3, +1, a3, a4);
  four_bar_closed_form(g, 0.3, -1, b3, b4);
  CHECK(std::abs(wrap(a4 - b4)) > 0.5);
}

TEST_CASE("loop closure errors: unreachable closure and singular constraint Jacobian", "[closed][errors]") {
  {  // coupler too short to reach the rocker for any crank angle
    FourBar g;
    g.b = 0.05;
    const RigidLoopModel rm(four_bar(g));
    RigidLoopData d(rm);
    CHECK_THROWS_AS(assemble(rm, d, Eigen::VectorXd::Zero(3)), LoopClosureError);
    CHECK_THROWS_WITH(assemble(rm, d, Eigen::VectorXd::Zero(3)),
                      Catch::Contains("coupler_rocker") && Catch::Contains("cannot close"));
  }
  {  // a parallelogram folded flat: the passive rates are not determined
    FourBar g;
    g.a = g.c = 0.2;
    g.b = g.d = 0.4;
    const RigidLoopModel rm(four_bar(g));
    RigidLoopData d(rm);
    const Eigen::VectorXd q = Eigen::VectorXd::Zero(3);  // all links on the x axis: closed
    REQUIRE(loop_residual(rm, d, q).cwiseAbs().maxCoeff() < 1e-14);
    CHECK_THROWS_WITH(assemble_velocity(rm, d, q, Eigen::VectorXd::Ones(1)), Catch::Contains("singular"));
  }
  {  // the actuated joint listed last still ends up in the spanning tree
    ClosedLinkModel m;
    const Eigen::Vector3d axis(0, -1, 0);
    const Eigen::Matrix3d I = 1e-3 * Eigen::Matrix3d::Identity();
    const int l1 = m.add_link("crank", 0.5, Eigen::Vector3d::Zero(), I);
    const int l2 = m.add_link("coupler", 1.0, Eigen::Vector3d::Zero(), I);
    const int l3 = m.add_link("rocker", 0.8, Eigen::Vector3d::Zero(), I);
    const SE3 o;
    m.add_joint("a", 0, l1, o, o, joint_params(1, 0, 1, 0, DriveType::Passive), axis);
    m.add_joint("b", l1, l2, o, o, joint_params(1, 0, 1, 0, DriveType::Passive), axis);
    m.add_joint("c", 0, l3, o, o, joint_params(1, 0, 1, 0, DriveType::Passive), axis);
    m.add_joint("motor", l3, l2, o, o, joint_params(1, 0, 1, 0, DriveType::Gear), axis);
    const RigidLoopModel rm(m);
    CHECK(rm.dof(3) >= 0);
    REQUIRE(rm.loops.size() == 1);
    CHECK(rm.loops[0].name != "motor");
    // two actuated joints closing a loop on their own cannot both be tree joints
    ClosedLinkModel m2;
    const int k1 = m2.add_link("k1", 1.0, Eigen::Vector3d::Zero(), I);
    m2.add_joint("m1", 0, k1, o, o, joint_params(1, 0, 1, 0, DriveType::Gear), axis);
    m2.add_joint("m2", 0, k1, o, o, joint_params(1, 0, 1, 0, DriveType::Gear), axis);
    CHECK_THROWS_WITH(RigidLoopModel(m2), Catch::Contains("'m2'") && Catch::Contains("actuated"));
  }
}

TEST_CASE("constrained forward dynamics: constraints hold and the virtual work vanishes", "[closed][dynamics]") {
  const FourBar g;
  const RigidLoopModel rm(four_bar(g));
  RigidLoopData d(rm);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(3);
    const double th2 = M_PI * U(rng);
    double th3, th4;
    four_bar_closed_form(g, th2, +1, th3, th4);
    q0 << th2, th3 - th2, th4;
    const Eigen::VectorXd q = assemble(rm, d, q0).q;
    const Eigen::VectorXd v = assemble_velocity(rm, d, q, Eigen::VectorXd::Constant(1, 5 * U(rng)));
    const Eigen::VectorXd G = assemble_velocity(rm, d, q, Eigen::VectorXd::Ones(1));  // admissible direction
    const Eigen::VectorXd tau = Eigen::Vector3d(U(rng), U(rng), U(rng));
    const Eigen::VectorXd cd_a = constrained_forward_dynamics(rm, d, q, v, tau);
    CHECK(d.rank == 2);  // 5 constraint rows of a planar loop, 2 independent
    const Eigen::MatrixXd& J = loop_jacobian(rm, d, q);
    const Eigen::VectorXd acc_residual = J * cd_a + loop_bias_acceleration(rm, d, q, v);
    CHECK(acc_residual.cwiseAbs().maxCoeff() < 1e-9);
    // d'Alembert: G^T (M a + h - tau) = 0 (rnea(q, v, a) = M a + h)
    Data td(rm.tree);
    const Eigen::VectorXd id = rnea(rm.tree, td, q, v, cd_a);
    CHECK(std::abs(G.dot(id - tau)) < 1e-9 * (1 + tau.norm()));
    // the parallel inverse dynamics gives back the crank torque that produces a crank acceleration
    loop_inverse_dynamics(rm, d, q, q.segment<1>(rm.actuated[0]), v.segment<1>(rm.actuated[0]),
                          Eigen::VectorXd::Constant(1, 2.0));
    const Eigen::VectorXd pid_q = d.q, pid_v = d.v;
    Eigen::VectorXd tau_a = Eigen::VectorXd::Zero(3);
    tau_a[rm.actuated[0]] = d.u[0];
    const Eigen::VectorXd back_a = constrained_forward_dynamics(rm, d, pid_q, pid_v, tau_a);
    CHECK(back_a[rm.actuated[0]] == Approx(2.0).epsilon(1e-8));
    CHECK((pid_q - q).norm() < 1e-9);
  }
}

TEST_CASE("an undamped rigid four-bar conserves energy when projected onto its constraints", "[closed][energy]") {
  const FourBar g;
  const RigidLoopModel rm(four_bar(g, 1e7, 0, 1e5, 0, DriveType::Passive));
  RigidLoopData d(rm);
  const Eigen::VectorXd q0 = assembled_four_bar(g, rm, d, 0.4);
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(3);
  const double E0 = loop_energy(rm, d, q0, v0);
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(11, 0, 1.0);
  SimulationOptions opt;
  opt.method = SimulationOptions::Method::RK4;
  opt.step = 1e-3;
  const SimulationResult r = simulate(rm, q0, v0, t, nullptr, opt);
  double drift = 0;
  for (Eigen::Index k = 0; k < t.size(); ++k)
    drift = std::max(drift, std::abs(loop_energy(rm, d, r.q.row(k).transpose(), r.v.row(k).transpose()) - E0));
  const double scale = 1.8 * 9.81 * 0.3;  // m g h of the swing
  CHECK(drift < 1e-6 * scale);
  CHECK(constraint_error(rm, d, r) < 1e-11);
  // it moves (the check is not trivially satisfied)
  CHECK((r.q.row(t.size() - 1) - r.q.row(0)).norm() > 0.1);
  // without projection and without Baumgarte terms the constraints drift
  opt.project = false;
  opt.step = 1e-2;
  const SimulationResult r2 = simulate(rm, q0, v0, t, nullptr, opt);
  CHECK(constraint_error(rm, d, r2) > 100 * constraint_error(rm, d, r));
}

TEST_CASE("compliant closed-link dynamics: the undamped four-bar conserves energy, quaternions stay unit",
          "[closed][compliant][energy]") {
  const FourBar g;
  const ClosedLinkModel m = four_bar(g, 2e5, 0, 2e3, 0, DriveType::Gear);
  const RigidLoopModel rm(m);
  RigidLoopData d(rm);
  const Eigen::VectorXd q0 = assembled_four_bar(g, rm, d, 0.4);
  ClosedLinkState x0 = undeformed_closed_link_state(rm, d, q0, Eigen::VectorXd::Zero(3));
  x0.theta_dot[0] = 20;  // the rotor spins up the crank through the gear spring
  ClosedLinkData work(m);
  const double E0 = closed_link_energy(m, work, x0);
  REQUIRE(work.potential.sum() < 1e-12);  // undeformed
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(6, 0, 0.05);
  SimulationOptions opt;
  opt.method = SimulationOptions::Method::CvodeBdf;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  const SimulationResult r = simulate(m, x0, t, nullptr, opt);
  double drift = 0, unit = 0, deformed = 0;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    const ClosedLinkState x = closed_link_state(m, r.q.row(k).transpose(), r.v.row(k).transpose());
    drift = std::max(drift, std::abs(closed_link_energy(m, work, x) - E0));
    deformed = std::max(deformed, work.potential.sum());
    for (int i = 0; i < m.nlinks(); ++i) unit = std::max(unit, std::abs(r.q.row(k).segment<4>(7 * i + 3).norm() - 1));
  }
  const double kinetic0 = 0.5 * 1e-4 * 20 * 20;  // the rotor's
  CHECK(deformed > 1e-3 * kinetic0);  // the springs take up energy
  CHECK(drift < 1e-6 * kinetic0);
  CHECK(unit < 1e-12);
}

TEST_CASE("compliant closed-link four-bar converges to the rigid loop as stiffness grows", "[closed][compliant][limit]") {
  const FourBar g;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(3, 0, 0.2);
  // rigid reference: the four-bar swinging under gravity, its crank geared to a free rotor (the
  // rigid loop carries the rotor as the tree's armature N^2 I_a)
  const RigidLoopModel rigid(four_bar(g, 1, 0, 1, 0, DriveType::Gear));
  REQUIRE(rigid.tree.armature[rigid.dof(0)] == Approx(10 * 10 * 1e-4));
  RigidLoopData rd(rigid);
  const Eigen::VectorXd q0 = assembled_four_bar(g, rigid, rd, 0.4);
  SimulationOptions ro;
  ro.method = SimulationOptions::Method::RK4;
  ro.step = 1e-4;
  const SimulationResult ref = simulate(rigid, q0, Eigen::VectorXd::Zero(3), t, nullptr, ro);
  const double crank_ref = ref.q(2, rigid.dof(0));
  REQUIRE(std::abs(crank_ref - 0.4) > 0.05);
  std::vector<double> err;
  for (double s : {1.0, 10.0, 100.0}) {
    // stiffness-proportional damping (critical for the stiff modes) keeps the runs smooth
    const ClosedLinkModel m = four_bar(g, 1e5 * s, 30 * std::sqrt(s), 1e3 * s, 0.3 * std::sqrt(s), DriveType::Gear);
    const RigidLoopModel rm(m);
    RigidLoopData d(rm);
    const ClosedLinkState x0 = undeformed_closed_link_state(rm, d, q0, Eigen::VectorXd::Zero(3));
    SimulationOptions opt;
    opt.rtol = 1e-8;
    opt.atol = 1e-10;
    const SimulationResult r = simulate(m, x0, t, nullptr, opt);
    ClosedLinkData work(m);
    err.push_back(std::abs(wrap(closed_link_joint_angles(m, work, r.q.row(2).transpose())[0] - crank_ref)));
  }
  INFO("crank angle error at t = 0.2 s for stiffness x1, x10, x100: " << err[0] << ", " << err[1] << ", " << err[2]);
  CHECK(err[1] < err[0] / 4);
  CHECK(err[2] < err[1] / 4);
  CHECK(err[2] < 1e-3);
}

TEST_CASE("the URDF four-bar with its geared crank converges to the rigid loop with the rotor at first order",
          "[closed][compliant][limit][rotor]") {
  // models/four_bar.urdf: crank geared (N = 10, I_a = 1e-4), released at rest from 0.4 rad under
  // gravity; its joint stiffnesses scaled by s. The compliant model starts undeformed, so the error
  // is the O(1/k) static sag and its oscillation: first order in 1/s.
  const ClosedLinkModel g = load_closed_link_urdf(kModels + "/four_bar.urdf");
  const RigidLoopModel rigid(g);
  RigidLoopData rd(rigid);
  const int crank = g.joint_index("crank"), rocker = g.joint_index("rocker");
  REQUIRE(rigid.tree.armature[rigid.dof(crank)] == Approx(10 * 10 * 1e-4));
  const Eigen::VectorXd q0 = assemble(rigid, rd, Eigen::Vector3d(0.4, -0.5, 1.6)).q;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(3, 0, T_END);
  SimulationOptions ro;
  ro.method = SimulationOptions::Method::RK4;
  ro.step = 1e-4;
  const SimulationResult ref = simulate(rigid, q0, Eigen::VectorXd::Zero(3), t, nullptr, ro);
  const double rocker_ref = ref.q(2, rigid.dof(rocker));
  REQUIRE(std::abs(rocker_ref - q0[rigid.dof(rocker)]) > 0.05);  // it moves
  std::vector<double> err;
  for (double s : {1.0, 1e2, 1e4}) {
    ClosedLinkModel m = g;
    for (ClosedLinkJoint& j : m.joints) {
      j.params.K_t *= s;
      j.params.K_r *= s;
    }
    const RigidLoopModel rm(m);
    RigidLoopData d(rm);
    const ClosedLinkState x0 = undeformed_closed_link_state(rm, d, q0, Eigen::VectorXd::Zero(3));
    SimulationOptions opt;
    opt.rtol = RTOL;
    opt.atol = ATOL;
    const SimulationResult r = simulate(m, x0, t, nullptr, opt);
    ClosedLinkData work(m);
    err.push_back(std::abs(wrap(closed_link_joint_angles(m, work, r.q.row(2).transpose())[rocker] - rocker_ref)));
  }
  INFO("rocker angle error at t = " << T_END << " s for stiffness x1, x1e2, x1e4: " << err[0] << ", " << err[1] << ", "
                                     << err[2]);
  // first order: each factor 100 in stiffness divides the error by about 100 (measured: 3.40e-6,
  // 3.52e-8, 3.59e-10 rad; without the rotor in the rigid loop the two are 0.1 rad apart)
  CHECK(err[0] < 1e-5);
  for (int k = 0; k < 2; ++k) {
    CHECK(err[k] / err[k + 1] > 50);
    CHECK(err[k] / err[k + 1] < 200);
  }
}

TEST_CASE("an undeformed compliant closed-link state has the rigid loop's energy, rotors included",
          "[closed][energy][rotor]") {
  struct Case {
    const char* file;
    Eigen::VectorXd guess;
  };
  const std::vector<Case> cases = {{"four_bar.urdf", Eigen::Vector3d(0.4, -0.5, 1.6)},
                                   {"seed_closed_link_3dof.urdf", Eigen::VectorXd()}};
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const Case& c : cases) {
    INFO(c.file);
    const ClosedLinkModel g = load_closed_link_urdf(kModels + "/" + c.file);
    const RigidLoopModel rm(g);
    RigidLoopData d(rm);
    REQUIRE(g.nrotors > 0);
    const Eigen::VectorXd q = assemble(rm, d, c.guess.size() ? c.guess : Eigen::VectorXd(Eigen::VectorXd::Zero(rm.nq()))).q;
    Eigen::VectorXd va(static_cast<Eigen::Index>(rm.actuated.size()));
    for (Eigen::Index k = 0; k < va.size(); ++k) va[k] = U(rng);
    const Eigen::VectorXd v = assemble_velocity(rm, d, q, va);
    const ClosedLinkState x = undeformed_closed_link_state(rm, d, q, v);
    ClosedLinkData work(g);
    const double E_compliant = closed_link_energy(g, work, x);
    CHECK(work.potential.sum() < 1e-20);  // undeformed
    const double E_rigid = loop_energy(rm, d, q, v);
    double rotors = 0;  // the rotors' kinetic energy, 1/2 N^2 I_a q_dot^2
    for (int j = 0; j < g.njoints(); ++j)
      if (g.rotor[j] >= 0) rotors += 0.5 * x.theta_dot[g.rotor[j]] * x.theta_dot[g.rotor[j]] *
                                     g.joints[j].axis.dot(g.joints[j].params.rotor_inertia * g.joints[j].axis);
    REQUIRE(rotors > 1e-3);
    CHECK(std::abs(E_compliant - E_rigid) < 1e-10 * (1 + std::abs(E_rigid)));
  }
}

TEST_CASE("rigid four-bar as an index-2 DAE under IDA: constraints held, energy kept, same motion as RK4",
          "[closed][dae]") {
  const FourBar g;
  const RigidLoopModel rm(four_bar(g, 1, 0, 1, 0, DriveType::Passive));
  RigidLoopData d(rm);
  const Eigen::VectorXd q0 = assembled_four_bar(g, rm, d, 0.4);
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(3);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(6, 0, 0.5);
  SimulationOptions ida;
  ida.method = SimulationOptions::Method::IdaBdf;
  ida.rtol = 1e-9;
  ida.atol = 1e-11;
  const SimulationResult r = simulate(rm, q0, v0, t, nullptr, ida);
  SimulationOptions rk;
  rk.method = SimulationOptions::Method::RK4;
  rk.step = 2e-4;
  const SimulationResult ref = simulate(rm, q0, v0, t, nullptr, rk);
  CHECK(constraint_error(rm, d, r) < 1e-9);
  CHECK((r.q.bottomRows(1) - ref.q.bottomRows(1)).cwiseAbs().maxCoeff() < 1e-5);
  const double E0 = loop_energy(rm, d, q0, v0);
  double drift = 0;
  for (Eigen::Index k = 0; k < t.size(); ++k)
    drift = std::max(drift, std::abs(loop_energy(rm, d, r.q.row(k).transpose(), r.v.row(k).transpose()) - E0));
  CHECK(drift < 1e-5 * (1.8 * 9.81 * 0.3));
  CHECK(r.stats.steps > 0);
}

TEST_CASE("rigid four-bar at tight tolerances: CVODE with projection and IDA succeed or refuse up front",
          "[closed][dae][tolerances]") {
  // models/four_bar.urdf swinging for 1 s from 0.4 rad. Before: CVODE's step size collapsed to 0
  // (reported as CV_ILL_INPUT, "tout too far back") at rtol <= 1e-11 because the projection held
  // |phi| only to LoopOptions::tolerance = 1e-12, at the size of the error tolerance; IDA failed at
  // t = 0 with IDA_CONV_FAIL at atol <= 1e-11 because its first step (~atol / |a0|) was so small that
  // the Newton iteration of the index-2 system broke down.
  const ClosedLinkModel g = load_closed_link_urdf(kModels + "/four_bar.urdf");
  const RigidLoopModel rm(g);
  RigidLoopData d(rm);
  const Eigen::VectorXd q0 = assemble(rm, d, Eigen::Vector3d(0.4, -0.5, 1.6)).q;
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(3);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(21, 0, 1.0);
  SimulationOptions rk;
  rk.method = SimulationOptions::Method::RK4;
  rk.step = 1e-4;
  const SimulationResult ref = simulate(rm, q0, v0, t, nullptr, rk);
  auto final_error = [&](const SimulationResult& r) { return (r.q.bottomRows(1) - ref.q.bottomRows(1)).cwiseAbs().maxCoeff(); };
  for (const auto& [rtol, atol] : {std::pair<double, double>{1e-11, 1e-12}, {1e-12, 1e-12}, {1e-12, 1e-13}}) {
    INFO("CVODE rtol = " << rtol << ", atol = " << atol);
    SimulationOptions o;
    o.rtol = rtol;
    o.atol = atol;
    const SimulationResult r = simulate(rm, q0, v0, t, nullptr, o);
    CHECK(final_error(r) < 1e-7);
    CHECK(constraint_error(rm, d, r) < 1e-12);  // outputs are interpolated between projected steps
  }
  for (double atol : {1e-11, 1e-12, 1e-13}) {
    INFO("IDA atol = " << atol);
    SimulationOptions o;
    o.method = SimulationOptions::Method::IdaBdf;
    o.rtol = 1e-9;
    o.atol = atol;
    const SimulationResult r = simulate(rm, q0, v0, t, nullptr, o);
    CHECK(final_error(r) < 1e-5);
    CHECK(constraint_error(rm, d, r) < 1e-9);
  }
  // below what double precision can hold the constraints to: refused before integrating, saying why
  SimulationOptions o;
  o.rtol = 1e-15;
  o.atol = 1e-15;
  CHECK_THROWS_AS(simulate(rm, q0, v0, t, nullptr, o), ArgumentError);
  CHECK_THROWS_WITH(simulate(rm, q0, v0, t, nullptr, o),
                    Catch::Contains("too tight for CVODE with projection") && Catch::Contains("double precision") &&
                        Catch::Contains("use rtol and atol >="));
  o.project = false;  // Baumgarte or nothing: no projection, no floor
  o.rtol = o.atol = 1e-13;
  o.loop.baumgarte_alpha = o.loop.baumgarte_beta = 20;
  CHECK_NOTHROW(simulate(rm, q0, v0, Eigen::VectorXd::LinSpaced(3, 0, 0.01), nullptr, o));
}

TEST_CASE("closed-link simulation: KLU with the coloured autodiff Jacobian equals dense difference quotients",
          "[closed][klu]") {
  const ClosedLinkModel m = load_closed_link_urdf(kModels + "/seed_closed_link_3dof.urdf");
  const RigidLoopModel rm(m);
  RigidLoopData d(rm);
  ClosedLinkState x0 = undeformed_closed_link_state(rm, d, Eigen::VectorXd::Zero(rm.nv()), Eigen::VectorXd::Zero(rm.nv()));
  auto traj = std::make_shared<PointToPointTrajectory>(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.5), 0.5,
                                                       AccelerationProfile::SecondDegree);
  PDController pd(m, traj);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(3, 0, 0.05);
  SimulationOptions sparse;  // the default for closed-link models: KLU, autodiff
  sparse.rtol = 1e-9;
  sparse.atol = 1e-12;
  SimulationOptions dense = sparse;
  dense.linear_solver = SimulationOptions::LinearSolver::Dense;
  dense.jacobian = SimulationOptions::Jacobian::FiniteDifference;
  const SimulationResult a = simulate(m, x0, t, &pd, sparse);
  const SimulationResult b = simulate(m, x0, t, &pd, dense);
  CHECK((a.q - b.q).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((a.v - b.v).cwiseAbs().maxCoeff() < 1e-6);
  ClosedLinkData work(m);
  for (int k = 0; k < t.size(); ++k)
    CHECK((closed_link_joint_angles(m, work, a.q.row(k).transpose()) -
           closed_link_joint_angles(m, work, b.q.row(k).transpose())).cwiseAbs().maxCoeff() < 1e-7);
  // the Newton iterations converge as well with the exact Jacobian as with difference quotients
  CHECK(a.stats.nonlinear_convergence_failures <= b.stats.nonlinear_convergence_failures + 2);
  SimulationOptions ida = sparse;
  ida.method = SimulationOptions::Method::IdaBdf;
  CHECK_THROWS_AS(simulate(m, x0, t, &pd, ida), ArgumentError);  // no projection in IDA
}

TEST_CASE("closed-link operation counts follow C = C_L L + C_A J_A + C_P J_P + C_J sum J_L exactly",
          "[closed][opcount]") {
  // fit the four coefficients on four graphs (trees have L = J, so one of them must close a loop:
  // a five-bar), then predict four others (a four-bar among them)
  struct G { int L; std::vector<std::pair<int, int>> joints; std::vector<bool> active; };
  auto build = [](const G& g) {
    ClosedLinkModel m;
    for (int i = 1; i <= g.L; ++i)
      m.add_link("l" + std::to_string(i), 1.0, Eigen::Vector3d(0.15, 0, 0), Eigen::Vector3d(0.01, 0.02, 0.025).asDiagonal().toDenseMatrix());
    for (std::size_t j = 0; j < g.joints.size(); ++j) {
      const SE3 at(Eigen::Matrix3d::Identity(), Eigen::Vector3d(g.joints[j].first ? 0.3 : 0.0, 0, 0));
      m.add_joint("j" + std::to_string(j), g.joints[j].first, g.joints[j].second, at, SE3(),
                  joint_params(1e7, 1e3, 1e5, 1e2, g.active[j] ? DriveType::Gear : DriveType::Passive),
                  Eigen::Vector3d::Unit(j % 2 ? 1 : 2));
    }
    return m;
  };
  auto count = [](const ClosedLinkModel& m) {
    ClosedLinkStateTpl<Counted> x(m);
    for (int i = 1; i <= m.nlinks(); ++i) {
      x.R[i] = Eigen::AngleAxisd(0.2 + 0.01 * i, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix().cast<Counted>();
      x.r[i] = Eigen::Vector3d(0.3 * i, 0.01, 0.02).cast<Counted>();
      x.v[i] = x.w[i] = Eigen::Vector3d(0.1, 0.2, 0.3).cast<Counted>();
    }
    for (int k = 0; k < m.nrotors; ++k) x.theta[k] = x.theta_dot[k] = Counted(0.3);
    ClosedLinkDataTpl<Counted> d(m);
    OpCountScope scope;
    closed_link_dynamics<Counted>(m, d, x, VectorX<Counted>::Constant(m.ninputs, Counted(0.1)));
    const OpCounts c = scope.counts();
    return Eigen::Vector2d(double(c.mul), double(c.additive()));
  };
  auto row = [](const ClosedLinkModel& m) {
    Eigen::RowVector4d r(m.nlinks(), 0, 0, 0);
    for (const auto& j : m.joints) {
      r[j.active() ? 1 : 2] += 1;
      r[3] += (j.ir != 0) + (j.it != 0);
    }
    return r;
  };
  const std::vector<G> fit_graphs = {{1, {{0, 1}}, {true}},
                                     {2, {{0, 1}, {1, 2}}, {true, false}},
                                     {2, {{0, 1}, {0, 2}}, {false, false}},
                                     {4, {{0, 1}, {1, 2}, {0, 3}, {3, 4}, {4, 2}}, {true, false, true, false, false}}};
  const std::vector<G> check_graphs = {{3, {{0, 1}, {1, 2}, {0, 3}, {3, 2}}, {true, false, false, false}},
                                       {3, {{0, 1}, {1, 2}, {2, 3}}, {true, true, true}},
                                       {4, {{0, 1}, {1, 2}, {2, 3}, {3, 4}}, {false, true, false, true}},
                                       {3, {{0, 1}, {0, 2}, {0, 3}}, {true, false, true}}};
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 4, 2> y;
  for (int k = 0; k < 4; ++k) {
    const ClosedLinkModel m = build(fit_graphs[static_cast<std::size_t>(k)]);
    A.row(k) = row(m);
    y.row(k) = count(m).transpose();
  }
  const Eigen::Matrix<double, 4, 2> C = A.fullPivLu().solve(y);
  for (const G& g : check_graphs) {
    const ClosedLinkModel m = build(g);
    const Eigen::Vector2d predicted = (row(m) * C).transpose();
    INFO("graph with " << m.nlinks() << " links, " << m.njoints() << " joints: predicted " << predicted.transpose()
                       << ", counted " << count(m).transpose() << "; coefficients " << C.transpose());
    CHECK(std::abs(predicted[0] - count(m)[0]) < 1e-6);
    CHECK(std::abs(predicted[1] - count(m)[1]) < 1e-6);
  }
}
