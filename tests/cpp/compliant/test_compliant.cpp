// Compliant joints, exact formulation: conservation of energy, power balance
// with dampers and backlash, zero forces at zero deformation, bad parameters.
#include <catch2/catch.hpp>

#include <functional>

#include "compliant_checks.hpp"
#include "test_models.hpp"

using namespace flexdyn;
using flexdyn_test::check_power_balance;
using flexdyn_test::energy_rate;
using flexdyn_test::random_state;

namespace {

/// A chain of n revolute joints (random axes and placements), every joint compliant with gear drive.
CompliantModel compliant_chain(int n, unsigned seed, const CompliantJointParams& p) {
  return flexdyn_test::all_compliant(flexdyn_test::random_revolute_chain(n, seed), p);
}

CompliantJointParams anisotropic(double scale) {
  CompliantJointParams p;
  p.K_t = scale * Eigen::Vector3d(400, 500, 600).asDiagonal();
  p.K_r = scale * (Eigen::Matrix3d() << 50, 5, 2, 5, 40, 3, 2, 3, 60).finished();
  p.rotor_inertia = Eigen::Vector3d(0.02, 0.02, 0.03).asDiagonal();
  p.gear_ratio = 7.0;
  return p;
}

/// `steps` RK4 steps of (q, v)' = (v, f(q, v)) on the configuration manifold.
template <typename F>
void rk4(const CompliantModel& cm, Eigen::VectorXd& q, Eigen::VectorXd& v, F&& f, double h, int steps,
         const std::function<void()>& after_step = {}) {
  for (int s = 0; s < steps; ++s) {
    const Eigen::VectorXd k1 = f(q, v);
    const Eigen::VectorXd v2 = v + 0.5 * h * k1, k2 = f(integrate(cm.augmented, q, 0.5 * h * v), v2);
    const Eigen::VectorXd v3 = v + 0.5 * h * k2, k3 = f(integrate(cm.augmented, q, 0.5 * h * v2), v3);
    const Eigen::VectorXd v4 = v + h * k3, k4 = f(integrate(cm.augmented, q, h * v3), v4);
    q = integrate(cm.augmented, q, h / 6 * (v + 2 * v2 + 2 * v3 + v4));
    v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (after_step) after_step();
  }
}

}  // namespace

TEST_CASE("zero deformation gives zero spring forces", "[compliant]") {
  const CompliantModel cm = compliant_chain(4, 1, anisotropic(1.0));
  CompliantData cd(cm);
  std::mt19937 rng(2);
  const Eigen::VectorXd qr = random_configuration(cm.rigid, rng);
  const Eigen::VectorXd q = cm.undeformed_configuration(qr);
  const Eigen::VectorXd v = cm.undeformed_velocity(qr, flexdyn_test::random_vector(4, rng));
  const Eigen::VectorXd tau = compliant_generalized_forces(cm, cd, q, v, Eigen::VectorXd::Zero(4));
  CHECK(tau.cwiseAbs().maxCoeff() < 1e-12);
  for (int i = 1; i <= 4; ++i) CHECK(cd.springs[i].delta.norm() < 1e-12);
  // the augmented tree at zero deformation places the links where the rigid model does
  Data rd(cm.rigid);
  forward_kinematics(cm.rigid, rd, qr);
  forward_kinematics(cm.augmented, cd.data, q);
  for (int i = 1; i <= 4; ++i) {
    CHECK((cd.data.oMi[cm.link_joint[i]].p - rd.oMi[i].p).norm() < 1e-12);
    CHECK((cd.data.oMi[cm.link_joint[i]].R - rd.oMi[i].R).norm() < 1e-12);
  }
}

TEST_CASE("undamped compliant arm conserves energy exactly (anisotropic stiffness)", "[compliant][energy]") {
  const CompliantModel cm = compliant_chain(5, 3, anisotropic(1.0));
  std::mt19937 rng(4);
  for (int k = 0; k < 10; ++k) {
    Eigen::VectorXd q, v;
    random_state(cm, rng, q, v);
    const Eigen::VectorXd u = Eigen::VectorXd::Zero(cm.nu());
    CompliantData cd(cm);
    const CompliantEnergy e = compliant_energy(cm, cd, q, v, u);
    const double rate = energy_rate(cm, q, v, u, 1e-4);
    INFO("E = " << e.total << ", dE/dt = " << rate);
    CHECK(std::abs(rate) < 1e-6 * (1 + std::abs(e.kinetic) + std::abs(e.elastic)));
  }
}

TEST_CASE("with dampers, motors and backlash dE/dt = motor power - dissipation", "[compliant][energy]") {
  for (BacklashLaw law : {BacklashLaw::PiecewiseLinear, BacklashLaw::Hertz, BacklashLaw::ContinuousTorque}) {
    CompliantJointParams p = anisotropic(1.0);
    p.B_t = 3.0 * Eigen::Matrix3d::Identity();
    p.B_r = (Eigen::Matrix3d() << 0.5, 0.1, 0, 0.1, 0.4, 0, 0, 0, 0.6).finished();
    p.rotor_damping = 0.01;
    p.backlash = 0.05;
    p.backlash_law = law;
    p.hertz_stiffness = 80.0;
    p.hunt_crossley = 2.0;
    const CompliantModel cm = compliant_chain(4, 5, p);
    std::mt19937 rng(6);
    check_power_balance(cm, rng, 10, law == BacklashLaw::Hertz ? "hertz" : "piecewise/continuous");
    if (law != BacklashLaw::ContinuousTorque) {
      Eigen::VectorXd q, v;
      random_state(cm, rng, q, v);
      CompliantData cd(cm);
      CHECK(compliant_energy(cm, cd, q, v, Eigen::VectorXd::Zero(cm.nu())).dissipation >= 0);
    }
  }
}

TEST_CASE("energy stays constant along an integrated undamped trajectory", "[compliant][energy]") {
  const CompliantModel cm = compliant_chain(3, 7, anisotropic(1.0));
  std::mt19937 rng(8);
  Eigen::VectorXd q, v;
  random_state(cm, rng, q, v);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(cm.nu());
  CompliantData cd(cm);
  const double E0 = compliant_energy(cm, cd, q, v, u).total;
  double drift = 0;
  auto f = [&](const Eigen::VectorXd& qq, const Eigen::VectorXd& vv) -> Eigen::VectorXd {
    return compliant_forward_dynamics(cm, cd, qq, vv, u);
  };
  rk4(cm, q, v, f, 1e-4, 1000, [&] { drift = std::max(drift, std::abs(compliant_energy(cm, cd, q, v, u).total - E0)); });
  INFO("E0 = " << E0 << ", max drift " << drift);
  CHECK(drift < 1e-5 * (1 + std::abs(E0)));
}

TEST_CASE("bad compliance parameters raise named errors", "[compliant][errors]") {
  Model rigid;
  rigid.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()), SE3(), "shoulder");
  rigid.append_body(1, Inertia(1.0, Eigen::Vector3d(0.3, 0, 0), 0.01 * Eigen::Matrix3d::Identity()));
  auto build = [&](const CompliantJointParams& p) {
    return CompliantModel(rigid, {false, true}, {CompliantJointParams(), p});
  };
  CompliantJointParams good = anisotropic(1.0);
  CHECK_NOTHROW(build(good));
  CompliantJointParams p = good;
  p.K_r(0, 0) = -1;
  CHECK_THROWS_WITH(build(p), Catch::Contains("joint 'shoulder'") && Catch::Contains("rotational stiffness"));
  p = good;
  p.K_t(0, 1) = 7;
  CHECK_THROWS_WITH(build(p), Catch::Contains("translational stiffness is not symmetric"));
  p = good;
  p.backlash = -0.1;
  CHECK_THROWS_WITH(build(p), Catch::Contains("backlash must be finite and >= 0"));
  p = good;
  p.rotor_inertia.setZero();
  CHECK_THROWS_WITH(build(p), Catch::Contains("needs the rotor's inertia, and none is given"));
  p.rotor_inertia = Eigen::Vector3d(1e-4, 1e-4, -1e-4).asDiagonal();
  CHECK_THROWS_WITH(build(p), Catch::Contains("rotor inertia must be positive definite"));
  p = good;
  p.gear_ratio = 0;
  CHECK_THROWS_WITH(build(p), Catch::Contains("gear ratio must be > 0"));
  CompliantModel cm = build(good);
  CompliantData cd(cm);
  Eigen::VectorXd q = cm.undeformed_configuration(Eigen::VectorXd::Zero(1));
  q[0] = std::nan("");
  CHECK_THROWS_WITH(compliant_forward_dynamics(cm, cd, q, Eigen::VectorXd::Zero(cm.nv()), Eigen::VectorXd::Zero(1)),
                    Catch::Contains("q[0]") && Catch::Contains("not finite"));
}

TEST_CASE("the seed arm's compliance is read from the URDF extension", "[compliant][urdf]") {
  const CompliantModel cm = load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  CHECK(cm.rigid.nv == 6);
  CHECK(cm.augmented.nv == 6 * 7);  // a free flyer and a rotor per joint
  const CompliantJointParams& p1 = cm.params[1];
  CHECK(cm.compliant[1]);
  CHECK(p1.K_t(0, 0) == Approx(1.65e7));
  CHECK(p1.K_t(0, 1) == 0.0);
  CHECK(p1.B_r(2, 2) == Approx(5.50e3));
  CHECK(p1.gear_ratio == Approx(60));
  CHECK(p1.rotor_inertia(1, 1) == Approx(1e-2));
  CHECK(p1.kp == Approx(79.6));
  CHECK(cm.params[6].K_r(0, 0) == Approx(2.58e3));
  const CompliantModel cm72 = load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof_table7_2.urdf");
  CHECK(cm72.params[5].B_t(0, 0) == Approx(3.73e3));
}

TEST_CASE("bad compliance elements raise UrdfError with file, line and joint", "[compliant][urdf][errors]") {
  auto robot = [](const std::string& comp, const std::string& type = "revolute") {
    return "<robot name=\"r\">\n<link name=\"base\"/>\n<joint name=\"j1\" type=\"" + type +
           "\"><parent link=\"base\"/><child link=\"l1\"/><axis xyz=\"0 0 1\"/>"
           "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n<flexdyn:compliance>\n" + comp +
           "\n</flexdyn:compliance></joint>\n<link name=\"l1\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" "
           "ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>\n</robot>";
  };
  const std::string ok_rest = "<rotational stiffness=\"100\"/><actuator rotor_inertia=\"0.01\" gear_ratio=\"10\"/>";
  CHECK_NOTHROW(load_compliant_urdf_string(robot("<translational stiffness=\"1e5\"/>" + ok_rest), false, "t.urdf"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<translational stiffness=\"1e5 x\"/>" + ok_rest), false, "t.urdf"),
                    Catch::Contains("t.urdf:5: joint 'j1'") && Catch::Contains("not a list of numbers"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<translational stiffness=\"1 2\"/>" + ok_rest), false, "t.urdf"),
                    Catch::Contains("1, 3 or 9 numbers"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<spring k=\"1\"/>" + ok_rest), false, "t.urdf"),
                    Catch::Contains("unknown element <spring>"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<translational stiffness=\"1e5\"/><backlash gap=\"-1\"/>" + ok_rest),
                                               false, "t.urdf"),
                    Catch::Contains("t.urdf:4") && Catch::Contains("backlash must be finite and >= 0"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<translational stiffness=\"-5\"/>" + ok_rest), false, "t.urdf"),
                    Catch::Contains("translational stiffness must be positive definite"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<translational stiffness=\"1e5\"/><rotational stiffness=\"100\"/>"
                                                     "<actuator gear_ratio=\"10\"/>"),
                                               false, "t.urdf"),
                    Catch::Contains("needs the rotor's inertia, and none is given"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<backlash law=\"soft\"/>" + ok_rest), false, "t.urdf"),
                    Catch::Contains("unknown backlash law 'soft'"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<translational stiffness=\"1e5\"/>" + ok_rest, "fixed"), false,
                                               "t.urdf"),
                    Catch::Contains("fixed joint"));
}

namespace {
/// One link (mass m, CoM at l along x) on a joint about y, gravity -z.
CompliantModel pendulum(double k_r, double k_t) {
  Model rigid;
  rigid.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitY()), SE3(), "hinge");
  rigid.append_body(1, Inertia(2.0, Eigen::Vector3d(0.5, 0, 0), 0.01 * Eigen::Matrix3d::Identity()));
  CompliantJointParams p = CompliantJointParams::isotropic(k_t, 0.0, k_r, 0.0);
  p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
  p.gear_ratio = 10;
  return CompliantModel(rigid, {false, true}, {CompliantJointParams(), p});
}
}  // namespace

TEST_CASE("static deflection of a pendulum link matches k delta = m g l cos(delta)", "[compliant][static]") {
  for (double k : {50.0, 500.0, 5e4}) {
    const CompliantModel cm = pendulum(k, 1e5);
    const StaticDeflectionResult res = static_deflection(cm, Eigen::VectorXd::Zero(1));
    CompliantData cd(cm);
    compliant_generalized_forces(cm, cd, res.q, Eigen::VectorXd::Zero(cm.nv()), res.u);
    const double delta = cd.springs[1].delta.y();
    double x = 0;  // scalar Newton on the closed form
    for (int it = 0; it < 50; ++it) x -= (k * x - 2.0 * 9.81 * 0.5 * std::cos(x)) / (k + 9.81 * std::sin(x));
    INFO("k = " << k << ": delta = " << delta << ", closed form " << x << ", iterations " << res.iterations);
    CHECK(delta == Approx(x).epsilon(1e-9));
    CHECK(cd.springs[1].d.z() == Approx(-2.0 * 9.81 / 1e5).epsilon(1e-6));  // the bearing sags by m g / k_t
    CHECK(res.iterations <= 8);
    // holding torque on the rotor: the gear spring's moment divided by N
    CHECK(res.u[0] == Approx(-k * x / 10).epsilon(1e-8));
  }
}

TEST_CASE("static deflection falls like 1/K and equals the steady state of a damped simulation",
          "[compliant][static]") {
  CompliantJointParams p = anisotropic(10.0);
  p.rotor_inertia = 0.05 * Eigen::Matrix3d::Identity();
  const CompliantModel base = compliant_chain(3, 9, p);
  std::mt19937 rng(10);
  const Eigen::VectorXd qr = random_configuration(base.rigid, rng);
  // 1/K: scale every stiffness by 10
  double previous = 0;
  for (double s : {1.0, 10.0, 100.0}) {
    CompliantJointParams ps = p;
    ps.K_t *= s;
    ps.K_r *= s;
    const CompliantModel cm(base.rigid, base.compliant, std::vector<CompliantJointParams>(4, ps));
    const StaticDeflectionResult res = static_deflection(cm, qr);
    CompliantData cd(cm);
    compliant_generalized_forces(cm, cd, res.q, Eigen::VectorXd::Zero(cm.nv()), res.u);
    const double size = cd.springs[1].delta.norm() + cd.springs[2].delta.norm() + cd.springs[3].delta.norm();
    if (previous > 0) CHECK(previous / size == Approx(10.0).epsilon(0.05));
    previous = size;
  }
  // damped simulation from the undeformed state with the holding torques and a stiff rotor PD
  p.B_t = 20.0 * Eigen::Matrix3d::Identity();
  p.B_r = 2.0 * Eigen::Matrix3d::Identity();
  const CompliantModel cm(base.rigid, base.compliant, std::vector<CompliantJointParams>(4, p));
  const StaticDeflectionResult res = static_deflection(cm, qr);
  CompliantData cd(cm);
  // the solution is an equilibrium of the dynamics with the holding inputs
  CHECK(compliant_forward_dynamics(cm, cd, res.q, Eigen::VectorXd::Zero(cm.nv()), res.u).cwiseAbs().maxCoeff() < 1e-8);
  Eigen::VectorXd q = cm.undeformed_configuration(qr), v = Eigen::VectorXd::Zero(cm.nv());
  const Eigen::VectorXd q_hold = q;
  auto f = [&](const Eigen::VectorXd& qq, const Eigen::VectorXd& vv) -> Eigen::VectorXd {
    Eigen::VectorXd u = res.u;
    for (int i = 1; i <= 3; ++i) {
      const auto& jr = cm.augmented.joints[cm.rotor_joint[i]];
      u[i - 1] += 50.0 * (q_hold[jr.idx_q] - qq[jr.idx_q]) - 5.0 * vv[jr.idx_v];
    }
    return compliant_forward_dynamics(cm, cd, qq, vv, u);
  };
  rk4(cm, q, v, f, 1e-3, 20000);  // 20 s: the slowest mode decays by about e^-20
  INFO("velocity left " << v.cwiseAbs().maxCoeff());
  CHECK(v.cwiseAbs().maxCoeff() < 1e-6);
  Data d_sim(cm.augmented), d_static(cm.augmented);
  forward_kinematics(cm.augmented, d_sim, q);
  forward_kinematics(cm.augmented, d_static, res.q);
  for (int i = 1; i <= 3; ++i) {
    const int j = cm.link_joint[i];
    CHECK((d_sim.oMi[j].p - d_static.oMi[j].p).norm() < 1e-7);
    CHECK((d_sim.oMi[j].R - d_static.oMi[j].R).norm() < 1e-7);
  }
}

TEST_CASE("static deflection reports non-convergence and handles a tip wrench", "[compliant][static][errors]") {
  const CompliantModel cm = pendulum(500.0, 1e5);
  StaticDeflectionOptions opt;
  opt.max_iterations = 1;
  CHECK_THROWS_AS(static_deflection(cm, Eigen::VectorXd::Zero(1), opt), ConvergenceError);
  CHECK_THROWS_WITH(static_deflection(cm, Eigen::VectorXd::Zero(1), opt),
                    Catch::Contains("did not converge in 1 iterations") && Catch::Contains("joint 'hinge'"));
  // a downward tip force F at x = 1 adds F l cos(delta) to the gravity torque
  Model rigid = cm.rigid;
  FrameTpl<double> tip;
  tip.name = "tip";
  tip.parent_joint = 1;
  tip.placement.p = Eigen::Vector3d(1.0, 0, 0);
  rigid.add_frame(tip);
  const CompliantModel cm2(rigid, cm.compliant, cm.params);
  StaticDeflectionOptions w;
  w.frame = cm2.augmented.frame_id("tip");
  w.wrench << 0, 0, -3.0, 0, 0, 0;
  const StaticDeflectionResult res = static_deflection(cm2, Eigen::VectorXd::Zero(1), w);
  CompliantData cd(cm2);
  compliant_generalized_forces(cm2, cd, res.q, Eigen::VectorXd::Zero(cm2.nv()), res.u);
  double x = 0;
  for (int it = 0; it < 50; ++it)
    x -= (500 * x - (9.81 + 3.0) * std::cos(x)) / (500 + (9.81 + 3.0) * std::sin(x));
  CHECK(cd.springs[1].delta.y() == Approx(x).epsilon(1e-9));
  StaticDeflectionOptions fp;
  fp.method = StaticDeflectionOptions::Method::FixedPoint;
  const StaticDeflectionResult res_fp = static_deflection(cm, Eigen::VectorXd::Zero(1), fp);
  CHECK((res_fp.q - static_deflection(cm, Eigen::VectorXd::Zero(1)).q).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("compliant inverse dynamics and forward dynamics agree", "[compliant][inverse]") {
  // a chain with joint 2 rigid, the others compliant
  CompliantModel all = compliant_chain(4, 12, anisotropic(1.0));
  std::vector<bool> which = all.compliant;
  which[2] = false;
  const CompliantModel cm(all.rigid, which, all.params);
  std::mt19937 rng(13);
  flexdyn_test::check_inverse_then_forward(cm, rng, 10);
}

TEST_CASE("rigid limit: holding torques converge to the rigid gravity torques like 1/K", "[compliant][rigid-limit]") {
  const CompliantModel seed = load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  const Eigen::VectorXd qr = (Eigen::VectorXd(6) << 0.3, -0.5, 0.8, 0.2, -0.4, 0.1).finished();
  Data rd(seed.rigid);
  const Eigen::VectorXd g = generalized_gravity(seed.rigid, rd, qr);
  double previous = 0;
  StaticDeflectionOptions tight;
  tight.tolerance = 1e-11;
  for (double scale : {1e-1, 1.0, 10.0, 100.0, 1e3, 1e4}) {  // K_t 1.0e5 .. 1.6e11 N/m, K_r 2.6e2 .. 4e10 N m/rad
    std::vector<CompliantJointParams> par = seed.params;
    for (auto& p : par) {
      p.K_t *= scale;
      p.K_r *= scale;
    }
    const CompliantModel cm(seed.rigid, seed.compliant, par);
    const StaticDeflectionResult res = static_deflection(cm, qr, tight);
    CompliantData cd(cm);
    const Eigen::VectorXd u = compliant_inverse_dynamics(cm, cd, res.q, Eigen::VectorXd::Zero(cm.nv()),
                                                         Eigen::VectorXd::Zero(6));
    // link-side torque N u (the rotors are at rest, so no rotor inertia terms)
    const double err = (60.0 * u - g).cwiseAbs().maxCoeff();
    INFO("stiffness scale " << scale << ": max |N u - g| = " << err);
    if (previous > 0) CHECK(previous / err == Approx(10.0).epsilon(0.1));
    previous = err;
    CHECK((u - res.u).cwiseAbs().maxCoeff() < 1e-6 * (1 + u.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("end-effector error: zero without deformation, the lever-arm sag of a pendulum", "[compliant][ee]") {
  Model rigid = pendulum(500.0, 1e5).rigid;
  FrameTpl<double> tip;
  tip.name = "tip";
  tip.parent_joint = 1;
  tip.placement.p = Eigen::Vector3d(1.0, 0, 0);
  tip.type = FrameType::Body;
  rigid.add_frame(tip);
  const CompliantModel base = pendulum(500.0, 1e5);
  const CompliantModel cm(rigid, base.compliant, base.params);
  const Eigen::VectorXd q0 = cm.undeformed_configuration(Eigen::VectorXd::Constant(1, 0.4));
  const EndEffectorError e0 = end_effector_error(cm, q0, "tip");
  CHECK(e0.position.norm() < 1e-14);
  CHECK(e0.orientation.norm() < 1e-14);
  CHECK(sensed_configuration(cm, q0)[0] == Approx(0.4));
  // under gravity: the link rotates by delta about y and sags by m g / k_t: tip error in closed form
  const StaticDeflectionResult res = static_deflection(cm, Eigen::VectorXd::Zero(1));
  double x = 0;
  for (int it = 0; it < 50; ++it) x -= (500 * x - 9.81 * std::cos(x)) / (500 + 9.81 * std::sin(x));
  const EndEffectorError e = end_effector_error(cm, res.q, "tip");
  CHECK(e.position.x() == Approx(std::cos(x) - 1.0).epsilon(1e-8));
  CHECK(e.position.z() == Approx(-std::sin(x) - 2.0 * 9.81 / 1e5).epsilon(1e-8));
  CHECK(e.orientation.y() == Approx(x).epsilon(1e-9));
}

TEST_CASE("direct-drive and passive compliant joints: free axial rotation, exact energy balance", "[compliant][direct]") {
  CompliantJointParams p;
  p.K_t = Eigen::Vector3d(400, 500, 600).asDiagonal();
  p.B_t = 2.0 * Eigen::Matrix3d::Identity();
  std::mt19937 rng0(20);
  std::srand(20);
  Model rigid;
  for (int i = 1; i <= 4; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Random().normalized();
    rigid.add_joint(i - 1, JointModelTpl<double>::make(JointType::Revolute, axis), flexdyn_test::random_placement(rng0),
                    "j" + std::to_string(i));
    rigid.append_body(i, flexdyn_test::random_inertia(rng0));
  }
  std::vector<CompliantJointParams> par(5);
  for (int i = 1; i <= 4; ++i) {
    const Eigen::Vector3d a = rigid.joints[i].axis;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a * a.transpose();
    par[i] = p;
    par[i].K_r = 50.0 * P + 7.0 * a * a.transpose();  // the axial value is ignored
    par[i].B_r = 0.3 * P;
    par[i].drive = i % 2 ? DriveType::Direct : DriveType::Passive;
  }
  const CompliantModel cm(rigid, std::vector<bool>(5, true), par);
  CHECK(cm.augmented.nv == 4 * 6);  // no rotors
  std::mt19937 rng(21);
  check_power_balance(cm, rng, 8, "direct/passive");
  {
    Eigen::VectorXd q, v;
    random_state(cm, rng, q, v);
    CompliantData cd(cm);
    compliant_generalized_forces(cm, cd, q, v, Eigen::VectorXd::Zero(4));
    for (int i = 1; i <= 4; ++i) CHECK(std::abs(rigid.joints[i].axis.dot(cd.springs[i].delta)) < 1e-12);
  }
  // a free axial rotation: the joint angle changes nothing but the sensed configuration
  const Eigen::VectorXd q1 = cm.undeformed_configuration(Eigen::VectorXd::Constant(4, 0.2));
  CompliantData cd(cm);
  CHECK(compliant_generalized_forces(cm, cd, q1, Eigen::VectorXd::Zero(cm.nv()), Eigen::VectorXd::Zero(4))
            .cwiseAbs().maxCoeff() < 1e-12);
  CHECK(sensed_configuration(cm, q1)[2] == Approx(0.2));
  // anisotropic tilt stiffness is refused for direct drive
  par[1].K_r = Eigen::Vector3d(10, 20, 30).asDiagonal();
  par[1].drive = DriveType::Direct;
  CHECK_THROWS_WITH(CompliantModel(rigid, std::vector<bool>(5, true), par),
                    Catch::Contains("joint 'j1'") && Catch::Contains("perpendicular"));
  CHECK_THROWS_WITH(static_deflection(cm, Eigen::VectorXd::Zero(4)), Catch::Contains("direct-drive or passive"));
}

TEST_CASE("rigid limit in motion: motor torques converge to rigid RNEA plus rotor terms like 1/K",
          "[compliant][rigid-limit]") {
  const CompliantModel seed = load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  const Eigen::VectorXd qr = (Eigen::VectorXd(6) << 0.3, -0.5, 0.8, 0.2, -0.4, 0.1).finished();
  const Eigen::VectorXd vr = (Eigen::VectorXd(6) << 0.4, -0.3, 0.5, 0.6, -0.2, 0.3).finished();
  const Eigen::VectorXd ar = (Eigen::VectorXd(6) << 1.0, 0.5, -0.8, 1.2, 0.7, -0.4).finished();
  // Reference: RNEA of the rigid arm with the rotors as bodies (rotor joints at theta = N q), the rigid
  // core being the one cross-checked against Pinocchio; the gear supplies the link torque:
  // u = tau_rotor + tau_link / N + b N q_dot.
  Model ref;
  std::vector<int> link_of(7, 0), rotor_of(7, 0);
  for (int i = 1; i <= 6; ++i) {
    const auto rz = JointModelTpl<double>::make(JointType::Revolute, seed.rigid.joints[i].axis);
    rotor_of[i] = ref.add_joint(link_of[seed.rigid.parents[i]], rz, seed.rigid.placements[i], "r" + std::to_string(i));
    ref.append_body(rotor_of[i], Inertia(0.0, Eigen::Vector3d::Zero(), seed.params[i].rotor_inertia));
    link_of[i] = ref.add_joint(link_of[seed.rigid.parents[i]], rz, seed.rigid.placements[i], "l" + std::to_string(i));
    ref.append_body(link_of[i], seed.rigid.inertias[i]);
  }
  Eigen::VectorXd q_ref(12), v_ref(12), a_ref(12);
  for (int i = 1; i <= 6; ++i) {
    const int r = ref.joints[rotor_of[i]].idx_v, l = ref.joints[link_of[i]].idx_v;
    q_ref[r] = 60 * qr[i - 1]; v_ref[r] = 60 * vr[i - 1]; a_ref[r] = 60 * ar[i - 1];
    q_ref[l] = qr[i - 1]; v_ref[l] = vr[i - 1]; a_ref[l] = ar[i - 1];
  }
  Data refd(ref);
  const Eigen::VectorXd tau_ref = rnea(ref, refd, q_ref, v_ref, a_ref);
  Eigen::VectorXd u_ref(6);
  for (int i = 1; i <= 6; ++i)
    u_ref[i - 1] = tau_ref[ref.joints[rotor_of[i]].idx_v] + tau_ref[ref.joints[link_of[i]].idx_v] / 60.0 +
                   seed.params[i].rotor_damping * 60.0 * vr[i - 1];  // rotor viscous damping

  double previous = 0;
  for (double scale : {1.0, 10.0, 100.0, 1e3}) {
    std::vector<CompliantJointParams> par = seed.params;
    for (auto& p : par) {
      p.K_t *= scale;
      p.K_r *= scale;
      p.B_t.setZero();  // undamped: the quasi-steady deformation rates (O(1/K)) are neglected below
      p.B_r.setZero();
    }
    const CompliantModel cm(seed.rigid, seed.compliant, par);
    CompliantData cd(cm);
    // the deformation that makes the links follow the rigid motion: FF accelerations [0; a qdd]
    Eigen::VectorXd q = static_deflection(cm, qr).q;
    const Eigen::VectorXd v = cm.undeformed_velocity(qr, vr);
    auto residual = [&](const Eigen::VectorXd& qq) {
      compliant_inverse_dynamics(cm, cd, qq, v, ar);
      Eigen::VectorXd r(36);
      for (int i = 1; i <= 6; ++i) {
        const int iv = cm.augmented.joints[cm.link_joint[i]].idx_v;
        Vector6<double> target = Vector6<double>::Zero();
        target.tail<3>() = cm.rigid.joints[i].axis * ar[i - 1];
        r.segment<6>(6 * (i - 1)) = cd.data.ddq.segment<6>(iv) - target;
      }
      return r;
    };
    for (int it = 0; it < 8; ++it) {  // Newton with a finite-difference Jacobian over the link poses
      const Eigen::VectorXd r0 = residual(q);
      Eigen::MatrixXd J(36, 36);
      const double h = 1e-9 / scale;
      for (int c = 0; c < 36; ++c) {
        Eigen::VectorXd dv = Eigen::VectorXd::Zero(cm.nv());
        dv[cm.augmented.joints[cm.link_joint[c / 6 + 1]].idx_v + c % 6] = h;
        J.col(c) = (residual(integrate(cm.augmented, q, dv)) - residual(integrate(cm.augmented, q, -dv))) / (2 * h);
      }
      const Eigen::VectorXd step = -J.partialPivLu().solve(r0);
      Eigen::VectorXd dv = Eigen::VectorXd::Zero(cm.nv());
      for (int c = 0; c < 36; ++c) dv[cm.augmented.joints[cm.link_joint[c / 6 + 1]].idx_v + c % 6] = step[c];
      q = integrate(cm.augmented, q, dv);
      if (step.cwiseAbs().maxCoeff() < 1e-15) break;
    }
    CHECK(residual(q).cwiseAbs().maxCoeff() < 1e-6);
    const Eigen::VectorXd u = compliant_inverse_dynamics(cm, cd, q, v, ar);
    const double err = (u - u_ref).cwiseAbs().maxCoeff();
    INFO("stiffness scale " << scale << ": max |u - u_ref| = " << err << " N m (|u_ref| " << u_ref.cwiseAbs().maxCoeff() << ")");
    if (previous > 0) CHECK(previous / err == Approx(10.0).epsilon(0.15));
    previous = err;
  }
}

namespace {

/// A chain alternating compliant revolute and compliant prismatic joints (random axes, placements).
CompliantModel mixed_chain(unsigned seed, BacklashLaw law, double backlash, double damping) {
  std::mt19937 rng(seed);
  std::srand(seed);
  Model rigid;
  for (int i = 1; i <= 4; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Random().normalized();
    const JointType t = i % 2 ? JointType::Prismatic : JointType::Revolute;
    const int id = rigid.add_joint(i - 1, JointModelTpl<double>::make(t, axis), flexdyn_test::random_placement(rng),
                                   "j" + std::to_string(i));
    rigid.append_body(id, flexdyn_test::random_inertia(rng));
  }
  CompliantJointParams p = anisotropic(1.0);
  p.B_t = damping * Eigen::Vector3d(2, 3, 4).asDiagonal();
  p.B_r = damping * Eigen::Matrix3d::Identity();
  p.backlash = backlash;
  p.backlash_law = law;
  p.hertz_stiffness = 3e3;
  p.hunt_crossley = 0.5;
  p.rotor_damping = damping * 0.1;
  return CompliantModel(rigid, std::vector<bool>(5, true), std::vector<CompliantJointParams>(5, p));
}

}  // namespace

TEST_CASE("compliant prismatic joints: exact power balance, undamped and with dampers and backlash",
          "[compliant][prismatic][energy]") {
  std::mt19937 rng(21);
  check_power_balance(mixed_chain(5, BacklashLaw::PiecewiseLinear, 0.0, 0.0), rng, 4, "undamped");
  check_power_balance(mixed_chain(6, BacklashLaw::PiecewiseLinear, 0.004, 1.0), rng, 4, "piecewise-linear");
  check_power_balance(mixed_chain(7, BacklashLaw::Hertz, 0.004, 1.0), rng, 4, "Hertz");
  check_power_balance(mixed_chain(8, BacklashLaw::ContinuousTorque, 0.004, 1.0), rng, 4, "continuous");
}

TEST_CASE("compliant prismatic joints: a lifted mass sags m g / k, inverse and forward dynamics agree",
          "[compliant][prismatic][static]") {
  Model rigid;
  const int id = rigid.add_joint(0, JointModelTpl<double>::make(JointType::Prismatic, Eigen::Vector3d::UnitZ()),
                                 SE3(), "lift");
  const double mass = 7.0, k = 2e5, N = 400.0;  // lead screw: 400 rad per metre
  rigid.append_body(id, Inertia(mass, Eigen::Vector3d::Zero(), 0.1 * Eigen::Matrix3d::Identity()));
  CompliantJointParams p = CompliantJointParams::isotropic(k, 10, 1e4, 1);
  p.rotor_inertia = 1e-4 * Eigen::Matrix3d::Identity();
  p.gear_ratio = N;
  const CompliantModel cm(rigid, {false, true}, {CompliantJointParams(), p});
  const StaticDeflectionResult res = static_deflection(cm, Eigen::VectorXd::Constant(1, 0.2));
  const auto& jl = cm.augmented.joints[cm.link_joint[1]];
  CHECK(res.q[jl.idx_q + 2] == Approx(0.2 - mass * 9.81 / k).epsilon(1e-9));  // X.p_z = q + d_z
  CHECK(std::abs(res.u[0]) == Approx(mass * 9.81 / N).epsilon(1e-9));       // the screw holds m g
  CHECK(sensed_configuration(cm, res.q)[0] == Approx(0.2));
  // inverse dynamics then forward dynamics at a moving state
  CompliantData cd(cm), cd2(cm);
  Eigen::VectorXd q = res.q, v = Eigen::VectorXd::Zero(cm.nv());
  v.setConstant(0.3);
  const Eigen::VectorXd u = compliant_inverse_dynamics(cm, cd, q, v, Eigen::VectorXd::Constant(1, 1.5));
  const Eigen::VectorXd ddq = compliant_forward_dynamics(cm, cd2, q, v, u);
  CHECK((ddq - cd.data.ddq).cwiseAbs().maxCoeff() < 1e-8 * (1 + ddq.cwiseAbs().maxCoeff()));
  CHECK(ddq[cm.augmented.joints[cm.rotor_joint[1]].idx_v] == Approx(N * 1.5).epsilon(1e-9));
  // the small-deformation formulation refuses it with a named error
  CHECK_THROWS_WITH(SmallDeformationModel(cm), Catch::Contains("'lift'") && Catch::Contains("prismatic"));
  p.drive = DriveType::Direct;
  CHECK_THROWS_WITH(CompliantModel(rigid, {false, true}, {CompliantJointParams(), p}), Catch::Contains("gear drive"));
}
