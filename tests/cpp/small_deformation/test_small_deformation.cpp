// The seed's small-deformation formulation: agreement with the exact
// formulation to O(delta^2), inverse/forward consistency, static deflection,
// operation counts within the seed's Tables 7.1 and 8.1, and bad input.
#include <catch2/catch.hpp>

#include "test_models.hpp"

using namespace flexdyn;

namespace {

/// Random chain: random placements and axes (general geometry), isotropic rotors.
CompliantModel random_compliant_chain(int n, unsigned seed, DriveType drive) {
  CompliantJointParams p;
  p.K_t = Eigen::Vector3d(4e5, 5e5, 6e5).asDiagonal();
  p.K_r = (Eigen::Matrix3d() << 5e3, 5e2, 2e2, 5e2, 4e3, 3e2, 2e2, 3e2, 6e3).finished();
  p.B_t = 20 * Eigen::Matrix3d::Identity();
  p.B_r = (Eigen::Matrix3d() << 2, 0.1, 0, 0.1, 1.5, 0.2, 0, 0.2, 1).finished();
  p.rotor_inertia = 0.02 * Eigen::Matrix3d::Identity();
  p.rotor_damping = 0.01;
  p.gear_ratio = 7.0;
  p.drive = drive;
  if (drive != DriveType::Gear) {  // direct drive and passive: isotropic tilt
    p.K_r = 5e3 * Eigen::Matrix3d::Identity();
    p.B_r = 2 * Eigen::Matrix3d::Identity();
  }
  return flexdyn_test::all_compliant(flexdyn_test::random_revolute_chain(n, seed), p);
}

/// The same robot with Stribeck rotor friction (gear drive) and rubber bearing friction on every joint.
CompliantModel with_friction(const CompliantModel& cm) {
  std::vector<CompliantJointParams> par = cm.params;
  for (std::size_t i = 1; i < par.size(); ++i) {
    if (par[i].drive == DriveType::Gear) par[i].rotor_friction = FrictionLaw::stribeck(0.2, 0.35, 0.3, 2, 0.01);
    par[i].joint_friction = FrictionLaw::rubber(0.5, 0.3, 0.44, 1.25, 0.05);
    par[i].friction_epsilon = 0.05;
  }
  return CompliantModel(cm.rigid, cm.compliant, par);
}

/// A small-deformation state: random motor angles and rates, deformations of size ~s.
void scaled_state(const SmallDeformationModel& sm, unsigned seed, double s, Eigen::VectorXd& x, Eigen::VectorXd& xd) {
  std::mt19937 rng(seed);
  x = Eigen::VectorXd::Zero(sm.nx());
  xd = Eigen::VectorXd::Zero(sm.nx());
  for (int i = 1; i <= sm.n(); ++i) {
    const int k = 7 * (i - 1);
    const Eigen::VectorXd r = flexdyn_test::random_vector(14, rng);
    x[k] = 2 * r[0];
    xd[k] = r[1];
    x.segment<3>(k + 1) = 0.1 * s * r.segment<3>(2);
    x.segment<3>(k + 4) = s * r.segment<3>(5);
    xd.segment<3>(k + 1) = 5 * s * r.segment<3>(8);
    xd.segment<3>(k + 4) = 50 * s * r.segment<3>(11);
    if (sm.joints[i].drive != DriveType::Gear) x[k + 6] = xd[k + 6] = 0;
  }
}

/// State acceleration of the exact formulation in small-deformation coordinates: gear drive
/// converts analytically; otherwise central differences of the converted rate along a short
/// exact trajectory (RK4 with step h each way).
Eigen::VectorXd exact_state_acceleration(const SmallDeformationModel& sm, const Eigen::VectorXd& x,
                                         const Eigen::VectorXd& xd, const Eigen::VectorXd& u) {
  const CompliantModel& cm = sm.compliant;
  Eigen::VectorXd q, v, xs, xds, xdd;
  small_to_exact_state(sm, x, xd, q, v);
  CompliantData cd(cm);
  const Eigen::VectorXd ddq = compliant_forward_dynamics(cm, cd, q, v, u);
  bool gear = true;
  for (int i = 1; i <= sm.n(); ++i) gear = gear && sm.joints[i].drive == DriveType::Gear;
  if (gear) {
    exact_to_small_state(sm, q, v, xs, xds, &ddq, &xdd);
    return xdd;
  }
  auto advance = [&](double h) {
    Eigen::VectorXd qq = q, vv = v;
    auto f = [&](const Eigen::VectorXd& qa, const Eigen::VectorXd& va) {
      return Eigen::VectorXd(compliant_forward_dynamics(cm, cd, qa, va, u));
    };
    const Eigen::VectorXd k1 = f(qq, vv);
    const Eigen::VectorXd v2 = vv + 0.5 * h * k1, k2 = f(integrate(cm.augmented, qq, 0.5 * h * vv), v2);
    const Eigen::VectorXd v3 = vv + 0.5 * h * k2, k3 = f(integrate(cm.augmented, qq, 0.5 * h * v2), v3);
    const Eigen::VectorXd v4 = vv + h * k3, k4 = f(integrate(cm.augmented, qq, h * v3), v4);
    qq = integrate(cm.augmented, qq, h / 6 * (vv + 2 * v2 + 2 * v3 + v4));
    vv += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    Eigen::VectorXd xo, xdo;
    exact_to_small_state(sm, qq, vv, xo, xdo);
    return xdo;
  };
  const double h = 1e-6;
  return (advance(h) - advance(-h)) / (2 * h);
}

double max_abs(const Eigen::VectorXd& v) { return v.cwiseAbs().maxCoeff(); }

/// The small model's state accelerations against the exact model's at deformation scales 1e-2,
/// 1e-3, 1e-4 (random inputs and states from the seeds): the relative difference is below 30 times
/// the scale and falls at least 5x per decade (relative O(delta), absolute O(delta^2)).
void check_second_order_agreement(const SmallDeformationModel& sm, const std::string& name, unsigned input_seed,
                                  unsigned state_seed) {
  SmallDeformationData d(sm);
  std::mt19937 rng(input_seed);
  const Eigen::VectorXd u = flexdyn_test::random_vector(sm.n(), rng);
  std::vector<double> err;
  for (double s : {1e-2, 1e-3, 1e-4}) {
    Eigen::VectorXd x, xd;
    scaled_state(sm, state_seed, s, x, xd);
    const Eigen::VectorXd small = small_deformation_forward_dynamics<double>(sm, d, x, xd, u);
    const Eigen::VectorXd exact = exact_state_acceleration(sm, x, xd, u);
    err.push_back(max_abs(small - exact) / max_abs(exact));
    INFO(name << ": deformation scale " << s << ", relative difference " << err.back());
    CHECK(err.back() < 30 * s);
  }
  INFO(name << ": the difference falls " << err[0] / err[1] << "x and " << err[1] / err[2]
            << "x per decade of deformation (relative: O(delta), absolute O(delta^2))");
  CHECK(err[0] / err[1] > 5);
  CHECK(err[1] / err[2] > 5);
}

}  // namespace

TEST_CASE("state conversion small <-> exact round-trips", "[small]") {
  for (DriveType drive : {DriveType::Gear, DriveType::Direct}) {
    const SmallDeformationModel sm(random_compliant_chain(4, 3, drive));
    Eigen::VectorXd x, xd, q, v, x2, xd2;
    scaled_state(sm, 5, 0.05, x, xd);
    small_to_exact_state(sm, x, xd, q, v);
    exact_to_small_state(sm, q, v, x2, xd2);
    CHECK(max_abs(x2 - x) < 1e-12);
    CHECK(max_abs(xd2 - xd) < 1e-12);
  }
}

TEST_CASE("small-deformation dynamics agree with the exact formulation to O(delta^2)", "[small]") {
  struct Case {
    const char* name;
    SmallDeformationModel sm;
  };
  std::vector<Case> cases;
  cases.push_back({"seed arm (Table 8.2)", SmallDeformationModel(load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf"))});
  cases.push_back({"random chain, gear drive", SmallDeformationModel(random_compliant_chain(5, 7, DriveType::Gear))});
  cases.push_back({"random chain, direct drive", SmallDeformationModel(random_compliant_chain(4, 8, DriveType::Direct))});
  for (const Case& c : cases) check_second_order_agreement(c.sm, c.name, 11, 21);
}

TEST_CASE("small-deformation inverse and forward dynamics agree, inverse matches the exact mode", "[small]") {
  // gear drive; direct drive (the motor torques couple the links); a mix with passive joints
  CompliantModel mixed = random_compliant_chain(6, 10, DriveType::Direct);
  std::vector<CompliantJointParams> par = mixed.params;
  par[2].drive = par[5].drive = DriveType::Gear;
  par[4].drive = DriveType::Passive;
  mixed = CompliantModel(mixed.rigid, mixed.compliant, par);
  // and each with rotor and bearing friction
  for (const CompliantModel& cm : {random_compliant_chain(5, 9, DriveType::Gear), random_compliant_chain(5, 9, DriveType::Direct),
                                   mixed, with_friction(random_compliant_chain(5, 9, DriveType::Gear)), with_friction(mixed)}) {
    const SmallDeformationModel sm(cm);
    SmallDeformationData d(sm), d2(sm);
    std::mt19937 rng(4);
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd x, xd;
      scaled_state(sm, 30 + trial, 1e-3, x, xd);
      const Eigen::VectorXd qdd = flexdyn_test::random_vector(sm.n(), rng, 3.0);
      const Eigen::VectorXd u = small_deformation_inverse_dynamics<double>(sm, d, x, xd, qdd);
      const Eigen::VectorXd xdd_fd = small_deformation_forward_dynamics<double>(sm, d2, x, xd, u);
      CHECK(max_abs(xdd_fd - d.xdd) < 1e-9 * (1 + max_abs(d.xdd)));
      for (int i = 1; i <= sm.n(); ++i)
        if (sm.joints[i].drive != DriveType::Passive) CHECK(xdd_fd[7 * (i - 1)] == Approx(qdd[i - 1]).epsilon(1e-9));
      if (sm.has_direct_drive) continue;
      // the exact formulation's inverse dynamics at the same state (gear drive)
      Eigen::VectorXd q, v;
      small_to_exact_state(sm, x, xd, q, v);
      CompliantData cd(sm.compliant);
      const Eigen::VectorXd u_exact = compliant_inverse_dynamics(sm.compliant, cd, q, v, qdd);
      CHECK(max_abs(u - u_exact) < 0.02 * max_abs(u_exact));
    }
  }
}

TEST_CASE("small-deformation friction: O(delta^2) from the exact model's, and it acts", "[small][friction]") {
  // gear drive, and a mix of gear, direct-drive and passive joints (inverse/forward: the test above)
  CompliantModel mixed = random_compliant_chain(5, 50, DriveType::Gear);
  std::vector<CompliantJointParams> par = mixed.params;
  par[3].drive = DriveType::Direct;
  par[4].drive = DriveType::Passive;
  for (int i : {3, 4}) {
    par[i].K_r = 5e3 * Eigen::Matrix3d::Identity();
    par[i].B_r = 2 * Eigen::Matrix3d::Identity();
  }
  mixed = CompliantModel(mixed.rigid, mixed.compliant, par);
  const CompliantModel geared = with_friction(random_compliant_chain(5, 50, DriveType::Gear));
  check_second_order_agreement(SmallDeformationModel(geared), "gear, friction", 51, 52);
  check_second_order_agreement(SmallDeformationModel(with_friction(mixed)), "mixed drives, friction", 51, 52);
  // the friction torques are there: without them the rotors accelerate differently
  const SmallDeformationModel with(geared), without(random_compliant_chain(5, 50, DriveType::Gear));
  SmallDeformationData dw(with), dn(without);
  Eigen::VectorXd x, xd;
  scaled_state(with, 53, 1e-3, x, xd);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(5);
  const Eigen::VectorXd a_with = small_deformation_forward_dynamics<double>(with, dw, x, xd, u);
  const Eigen::VectorXd a_without = small_deformation_forward_dynamics<double>(without, dn, x, xd, u);
  CHECK(max_abs(a_with - a_without) > 1e-3 * max_abs(a_without));
}

TEST_CASE("direct-drive static deflection holds the arm: zero accelerations, torques -> rigid gravity torques",
          "[small][static][direct]") {
  CompliantModel seed = load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  std::vector<CompliantJointParams> par = seed.params;
  for (auto& p : par) {
    p.drive = DriveType::Direct;
    p.K_r = p.K_r(0, 0) * Eigen::Matrix3d::Identity();
    p.B_r = p.B_r(0, 0) * Eigen::Matrix3d::Identity();
  }
  const Eigen::VectorXd qr = (Eigen::VectorXd(6) << 0.3, -0.5, 0.8, 0.2, -0.4, 0.1).finished();
  Data rd(seed.rigid);
  const Eigen::VectorXd g = generalized_gravity(seed.rigid, rd, qr);
  const SmallDeformationModel sm(CompliantModel(seed.rigid, seed.compliant, par));
  const StaticDeflectionResult res = static_deflection(sm, qr);
  SmallDeformationData d(sm);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(sm.nx());
  CHECK(max_abs(small_deformation_forward_dynamics<double>(sm, d, res.q, zero, res.u)) < 1e-6);
  INFO("holding torques " << res.u.transpose() << " vs rigid gravity torques " << g.transpose());
  CHECK(max_abs(res.u - g) < 5e-3 * max_abs(g));
}

TEST_CASE("small-deformation static deflection: O(delta^2) from the exact one, holding torques -> rigid like 1/K",
          "[small][static]") {
  const CompliantModel seed = load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  const Eigen::VectorXd qr = (Eigen::VectorXd(6) << 0.3, -0.5, 0.8, 0.2, -0.4, 0.1).finished();
  Data rd(seed.rigid);
  const Eigen::VectorXd g = generalized_gravity(seed.rigid, rd, qr);
  std::vector<double> diff, torque_err, size;
  for (double scale : {1e-1, 1.0, 10.0}) {
    std::vector<CompliantJointParams> par = seed.params;
    for (auto& p : par) {
      p.K_t *= scale;
      p.K_r *= scale;
    }
    const SmallDeformationModel sm(CompliantModel(seed.rigid, seed.compliant, par));
    const StaticDeflectionResult res = static_deflection(sm, qr);
    CHECK(res.iterations < 10);
    StaticDeflectionOptions tight;
    tight.tolerance = 1e-11;
    const StaticDeflectionResult ex = static_deflection(sm.compliant, qr, tight);
    Eigen::VectorXd xe, xde;
    exact_to_small_state(sm, ex.q, Eigen::VectorXd::Zero(sm.compliant.nv()), xe, xde);
    size.push_back(max_abs(xe - sm.undeformed_state(qr)));
    diff.push_back(max_abs(res.q - xe));
    torque_err.push_back(max_abs(60.0 * res.u - g));
    INFO("stiffness scale " << scale << ": deformation " << size.back() << ", small - exact " << diff.back()
                            << ", max |N u - g| " << torque_err.back());
    CHECK(diff.back() < 0.05 * size.back());
  }
  for (int k = 1; k < 3; ++k) {
    CHECK(size[k - 1] / size[k] == Approx(10).epsilon(0.2));
    CHECK(diff[k - 1] / diff[k] > 50);  // O(delta^2)
    CHECK(torque_err[k - 1] / torque_err[k] == Approx(10).epsilon(0.2));
  }
}

TEST_CASE("small-deformation energy drift of an undamped arm is reported and small", "[small][energy]") {
  const SmallDeformationModel sm(flexdyn_test::undamped_seed_arm());
  SmallDeformationData d(sm);
  const Eigen::VectorXd qr = (Eigen::VectorXd(6) << 0.3, -0.5, 0.8, 0.2, -0.4, 0.1).finished();
  Eigen::VectorXd x = static_deflection(sm, qr).q, xd = Eigen::VectorXd::Zero(sm.nx());
  for (int i = 1; i <= 6; ++i) xd[7 * (i - 1)] = 0.5;  // start moving: the springs ring
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(6);
  auto energy = [&]() {
    Eigen::VectorXd q, v;
    small_to_exact_state(sm, x, xd, q, v);
    CompliantData cd(sm.compliant);
    return compliant_energy(sm.compliant, cd, q, v, u);
  };
  const CompliantEnergy e0 = energy();
  const double h = 2e-5;
  double worst = 0;
  for (int step = 0; step < 2500; ++step) {  // 50 ms, RK4
    auto f = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      return Eigen::VectorXd(small_deformation_forward_dynamics<double>(sm, d, a, b, u));
    };
    const Eigen::VectorXd k1 = f(x, xd), v2 = xd + 0.5 * h * k1, k2 = f(x + 0.5 * h * xd, v2);
    const Eigen::VectorXd v3 = xd + 0.5 * h * k2, k3 = f(x + 0.5 * h * v2, v3);
    const Eigen::VectorXd v4 = xd + h * k3, k4 = f(x + h * v3, v4);
    x += h / 6 * (xd + 2 * v2 + 2 * v3 + v4);
    xd += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (step % 50 == 49) worst = std::max(worst, std::abs(energy().total - e0.total));
  }
  // the exact mode from the same state, same integrator
  Eigen::VectorXd q, v;
  small_to_exact_state(sm, static_deflection(sm, qr).q, Eigen::VectorXd::Zero(sm.nx()), q, v);
  Eigen::VectorXd xd0 = Eigen::VectorXd::Zero(sm.nx());
  for (int i = 1; i <= 6; ++i) xd0[7 * (i - 1)] = 0.5;
  {
    Eigen::VectorXd x0, unused;
    exact_to_small_state(sm, q, v, x0, unused);
    small_to_exact_state(sm, x0, xd0, q, v);
  }
  const CompliantModel& cm = sm.compliant;
  CompliantData cd(cm);
  const double E0 = compliant_energy(cm, cd, q, v, u).total;
  double worst_exact = 0;
  for (int step = 0; step < 2500; ++step) {
    auto f = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      return Eigen::VectorXd(compliant_forward_dynamics(cm, cd, a, b, u));
    };
    const Eigen::VectorXd k1 = f(q, v), v2 = v + 0.5 * h * k1, k2 = f(integrate(cm.augmented, q, 0.5 * h * v), v2);
    const Eigen::VectorXd v3 = v + 0.5 * h * k2, k3 = f(integrate(cm.augmented, q, 0.5 * h * v2), v3);
    const Eigen::VectorXd v4 = v + h * k3, k4 = f(integrate(cm.augmented, q, h * v3), v4);
    q = integrate(cm.augmented, q, h / 6 * (v + 2 * v2 + 2 * v3 + v4));
    v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (step % 50 == 49) worst_exact = std::max(worst_exact, std::abs(compliant_energy(cm, cd, q, v, u).total - E0));
  }
  INFO("kinetic energy at start " << e0.kinetic << " J; worst energy drift over 50 ms: small mode " << worst
                                  << " J, exact mode " << worst_exact << " J");
  CHECK(worst > 10 * worst_exact);     // first-order kinematics do not conserve energy exactly
  CHECK(worst < 1e-3 * e0.kinetic);    // but nearly
}

TEST_CASE("small-deformation model: bad input raises named errors", "[small][errors]") {
  CompliantModel cm = random_compliant_chain(3, 2, DriveType::Gear);
  {
    std::vector<bool> which = cm.compliant;
    which[2] = false;
    CHECK_THROWS_WITH(SmallDeformationModel(CompliantModel(cm.rigid, which, cm.params)),
                      Catch::Contains("'j2'") && Catch::Contains("rigid"));
  }
  {
    std::vector<CompliantJointParams> par = cm.params;
    par[3].rotor_inertia = Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal();
    CHECK_THROWS_WITH(SmallDeformationModel(CompliantModel(cm.rigid, cm.compliant, par)),
                      Catch::Contains("'j3'") && Catch::Contains("rotor inertia"));
  }
  {
    Model rigid = cm.rigid;
    rigid.inertias[2].mass = 0;
    CHECK_THROWS_WITH(SmallDeformationModel(CompliantModel(rigid, cm.compliant, cm.params)),
                      Catch::Contains("'j2'") && Catch::Contains("mass"));
  }
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(21), u = Eigen::VectorXd::Zero(3);
  const SmallDeformationModel sm(cm);
  SmallDeformationData d(sm);
  CHECK_THROWS_AS(small_deformation_forward_dynamics<double>(sm, d, Eigen::VectorXd::Zero(5), x, u), ArgumentError);
  Eigen::VectorXd bad = x;
  bad[3] = std::nan("");
  CHECK_THROWS_AS(small_deformation_forward_dynamics<double>(sm, d, bad, x, u), ArgumentError);
}

TEST_CASE("small-deformation operation counts are linear and within the seed's tables", "[small][opcount]") {
  // the bench chains: axes alternating z and y, links 0.3 m along x
  auto chain = [](int n, DriveType drive) {
    CompliantJointParams p = CompliantJointParams::isotropic(1e7, 1e3, 1e5, 1e2);
    p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
    p.gear_ratio = 60;
    p.drive = drive;
    return SmallDeformationModel(CompliantModel(flexdyn_test::serial_chain(n), std::vector<bool>(n + 1, true),
                                                std::vector<CompliantJointParams>(n + 1, p)));
  };
  struct Row {
    DriveType drive;
    SmallDeformationProblem problem;
    double mul_a, mul_b, add_a, add_b;  // the seed's bound
  };
  for (const Row& r : {Row{DriveType::Gear, SmallDeformationProblem::Forward, 280, -87, 236, -74},
                       Row{DriveType::Direct, SmallDeformationProblem::Forward, 251, -71, 210, -60},
                       Row{DriveType::Gear, SmallDeformationProblem::Inverse, 212, -6, 192, -12}}) {
    std::vector<OpCounts> c;
    for (int n = 1; n <= 8; ++n) {
      const SmallDeformationModel sm = chain(n, r.drive);
      SmallDeformationDataTpl<Counted> d(sm);
      VectorX<Counted> x = VectorX<Counted>::Constant(sm.nx(), Counted(1e-3));
      VectorX<Counted> xd = VectorX<Counted>::Constant(sm.nx(), Counted(0.2));
      if (r.drive != DriveType::Gear)
        for (int i = 0; i < n; ++i) x[7 * i + 6] = xd[7 * i + 6] = Counted(0.0);
      const VectorX<Counted> in = VectorX<Counted>::Constant(n, Counted(0.1));
      OpCountScope scope;
      small_deformation_dynamics<Counted>(sm, d, x, xd, in, r.problem);
      c.push_back(scope.counts());
      INFO("n = " << n << ": " << c.back().mul << " x, " << c.back().additive() << " +");
      CHECK(c.back().mul <= r.mul_a * n + r.mul_b);
      CHECK(c.back().additive() <= r.add_a * n + r.add_b);
    }
    for (std::size_t k = 2; k < c.size(); ++k) {  // exactly linear (from n = 2 on, the first link has no parent)
      CHECK(c[k].mul - c[k - 1].mul == c[k - 1].mul - c[k - 2].mul);
      CHECK(c[k].additive() - c[k - 1].additive() == c[k - 1].additive() - c[k - 2].additive());
    }
  }
}

TEST_CASE("static deflection with backlash: loaded gears rest one clearance further", "[small][static]") {
  const CompliantModel seed = load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  const Eigen::VectorXd qr = (Eigen::VectorXd(6) << 0.0, -0.6, 1.2, 0.0, 0.5, 0.0).finished();
  const StaticDeflectionResult tight = static_deflection(SmallDeformationModel(seed), qr);
  for (double b : {5e-5, 5e-4}) {
    std::vector<CompliantJointParams> par = seed.params;
    for (auto& p : par) p.backlash = b;
    const SmallDeformationModel sm(CompliantModel(seed.rigid, seed.compliant, par));
    const StaticDeflectionResult res = static_deflection(sm, qr);
    CHECK(res.iterations < 10);
    SmallDeformationData d(sm);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(sm.nx());
    CHECK(max_abs(small_deformation_forward_dynamics<double>(sm, d, res.q, zero, res.u)) < 1e-6);
    for (int i : {2, 3, 5}) {  // the joints gravity loads about their axes
      const double dz0 = tight.q[7 * (i - 1) + 6], dz = res.q[7 * (i - 1) + 6];
      INFO("joint " << i << ": gear twist " << dz0 << " without clearance, " << dz << " with b = " << b);
      CHECK(std::abs(dz - dz0) == Approx(b).epsilon(0.02));
      CHECK(dz * dz0 > 0);
    }
  }
}
