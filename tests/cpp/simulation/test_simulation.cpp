// Time integration: trajectories, closed-form oscillations under CVODE, RK4 and
// Newmark-beta, backlash events, agreement between integrators, errors.
#include <catch2/catch.hpp>

#include "energy_drift.hpp"
#include "test_models.hpp"

using namespace flexdyn;

namespace {

/// One link spinning about z on a torsional spring (CoM on the axis, no gravity): the gear twist
/// obeys I_zz delta'' = -k delta while the rotor is held (prescribed motion), omega = sqrt(k / I_zz).
SmallDeformationModel torsion_pendulum(double k, double backlash = 0.0, double damping = 0.0) {
  Model m;
  m.gravity.setZero();
  const int id = m.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()), SE3(), "j1");
  m.append_body(id, Inertia(2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, 0.4, 0.5).asDiagonal()));
  CompliantJointParams p = CompliantJointParams::isotropic(1e8, 0, 1e6, 0);
  p.K_r(2, 2) = k;
  p.B_r(2, 2) = damping;
  p.backlash = backlash;
  p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
  p.gear_ratio = 10;
  return SmallDeformationModel(CompliantModel(m, {false, true}, {CompliantJointParams(), p}));
}

Eigen::VectorXd linspace(double a, double b, int n) { return Eigen::VectorXd::LinSpaced(n, a, b); }

/// The motor-side angles q_i of a small-deformation state (its entries 7 (i - 1)).
Eigen::VectorXd motor_side(const Eigen::VectorXd& x) {
  Eigen::VectorXd q(x.size() / 7);
  for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = x[7 * i];
  return q;
}

}  // namespace

TEST_CASE("acceleration profiles integrate consistently and reach the goal", "[simulation][trajectory]") {
  for (auto prof : {AccelerationProfile::SecondDegree, AccelerationProfile::BangBang, AccelerationProfile::Triangular}) {
    const double peak = prof == AccelerationProfile::SecondDegree ? 6 : prof == AccelerationProfile::BangBang ? 4 : 8;
    double s, ds, dds, max_a = 0;
    PointToPointTrajectory::shape(prof, 1.0, s, ds, dds);
    CHECK(s == 1.0);
    PointToPointTrajectory::shape(prof, 0.5, s, ds, dds);
    CHECK(s == Approx(0.5));
    for (double tau = 0.01; tau < 0.99; tau += 0.0137) {
      const double h = 1e-6;
      double sp, dsp, ddsp, sm, dsm, ddsm;
      PointToPointTrajectory::shape(prof, tau + h, sp, dsp, ddsp);
      PointToPointTrajectory::shape(prof, tau - h, sm, dsm, ddsm);
      PointToPointTrajectory::shape(prof, tau, s, ds, dds);
      CHECK((sp - sm) / (2 * h) == Approx(ds).margin(1e-6));
      if (prof != AccelerationProfile::BangBang || std::abs(tau - 0.5) > 2 * h)
        CHECK((dsp - dsm) / (2 * h) == Approx(dds).margin(1e-5));
      max_a = std::max(max_a, std::abs(dds));
    }
    CHECK(max_a == Approx(peak).epsilon(0.02));
  }
  const PointToPointTrajectory traj(Eigen::Vector2d(0.1, -0.2), Eigen::Vector2d(0.6, 0.3), 2.0,
                                    AccelerationProfile::SecondDegree, 1.0);
  CHECK(traj(0.5).q[0] == 0.1);
  CHECK(traj(3.5).q[1] == Approx(0.3));
  CHECK(traj(2.0).q[0] == Approx(0.35));
  CHECK_THROWS_AS(PointToPointTrajectory(Eigen::Vector2d(0, 0), Eigen::Vector3d(0, 0, 0), 1.0,
                                         AccelerationProfile::BangBang),
                  ArgumentError);
}

TEST_CASE("splines pass through their knots with continuous derivatives", "[simulation][trajectory]") {
  const Eigen::VectorXd t = linspace(0, 2, 21);
  Eigen::MatrixXd q(21, 2);
  for (int k = 0; k < 21; ++k) q.row(k) << std::sin(t[k]), std::cos(2 * t[k]);
  const SplineTrajectory sp(t, q);
  for (int k = 0; k < 21; ++k) CHECK(sp(t[k]).q[0] == Approx(q(k, 0)).margin(1e-14));
  CHECK(sp(0.73).q[0] == Approx(std::sin(0.73)).epsilon(1e-4));
  CHECK(sp(0.73).qd[0] == Approx(std::cos(0.73)).epsilon(1e-3));
  const double h = 1e-6;
  CHECK((sp(1.01 + h).q[1] - sp(1.01 - h).q[1]) / (2 * h) == Approx(sp(1.01).qd[1]).epsilon(1e-6));
  CHECK_THROWS_AS(SplineTrajectory(Eigen::Vector2d(1, 1), Eigen::MatrixXd::Zero(2, 1)), ArgumentError);
}

TEST_CASE("a torsion pendulum oscillates at sqrt(k / I) under every integrator", "[simulation]") {
  const double k = 2e4, I = 0.5, w = std::sqrt(k / I), d0 = 1e-3;
  const SmallDeformationModel sm = torsion_pendulum(k);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7), xd = Eigen::VectorXd::Zero(7);
  x[6] = d0;
  const PointToPointTrajectory hold(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), 1.0, AccelerationProfile::BangBang);
  const Eigen::VectorXd t = linspace(0, 0.1, 51);
  struct M {
    SimulationOptions::Method method;
    double step, tol;
  };
  for (const M& m : {M{SimulationOptions::Method::CvodeBdf, 0, 1e-7}, M{SimulationOptions::Method::IdaBdf, 0, 1e-7},
                     M{SimulationOptions::Method::RK4, 2e-5, 1e-7},
                     M{SimulationOptions::Method::NewmarkBeta, 2e-5, 2e-4}, M{SimulationOptions::Method::Erk, 0, 1e-7},
                     M{SimulationOptions::Method::Dirk, 0, 1e-7}, M{SimulationOptions::Method::Auto, 0, 1e-7}}) {
    SimulationOptions opt;
    opt.method = m.method;
    opt.step = m.step;
    opt.rtol = 1e-10;
    opt.atol = 1e-14;
    const SimulationResult r = simulate_prescribed(sm, hold, x, xd, t, opt);
    double err = 0;
    for (int j = 0; j < t.size(); ++j) err = std::max(err, std::abs(r.q(j, 6) - d0 * std::cos(w * t[j])));
    INFO("method " << int(m.method) << ": max error " << err << " rad, " << r.stats.steps << " steps, "
                   << r.stats.rhs_evals << " rhs");
    CHECK(err < m.tol * 10);
    CHECK(r.stats.steps > 0);
    // the rotor is held: the motor balances the gear spring's reaction k delta / N on the rotor
    CHECK(r.u(10, 0) == Approx(-k * r.q(10, 6) / 10).epsilon(1e-6).margin(1e-9));
  }
}

TEST_CASE("generalized-alpha: second order, the average acceleration at rho_infinity = 1, high modes damped to rho_infinity per step", "[simulation]") {
  // the torsion pendulum (I_zz = 0.5) twisted by d0 from rest, its rotor held
  const double k = 2e4, w = std::sqrt(k / 0.5), d0 = 1e-3;
  const SmallDeformationModel sm = torsion_pendulum(k);
  const Eigen::VectorXd x = d0 * Eigen::VectorXd::Unit(7, 6), xd = Eigen::VectorXd::Zero(7);
  const PointToPointTrajectory hold(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), 1.0, AccelerationProfile::BangBang);
  SimulationOptions opt;
  auto run = [&](SimulationOptions::Method method, double rho, double h, const Eigen::VectorXd& t) {
    opt.method = method;
    opt.rho_infinity = rho;
    opt.step = h;
    return simulate_prescribed(sm, hold, x, xd, t, opt);
  };
  const Eigen::VectorXd t = linspace(0, 0.1, 51);
  auto error = [&](const SimulationResult& r) {
    double e = 0;
    for (int j = 0; j < t.size(); ++j) e = std::max(e, std::abs(r.q(j, 6) - d0 * std::cos(w * t[j])));
    return e;
  };
  for (double rho : {0.0, 0.5, 0.8}) {
    const double e1 = error(run(SimulationOptions::Method::GeneralizedAlpha, rho, 2e-4, t));
    const double e2 = error(run(SimulationOptions::Method::GeneralizedAlpha, rho, 1e-4, t));
    INFO("rho_infinity " << rho << ": errors " << e1 << ", " << e2);
    CHECK(e1 < 0.05 * d0);
    CHECK(e1 / e2 == Approx(4).epsilon(0.15));  // second order
  }
  // rho_infinity = 1 is the average acceleration (Newmark beta = 1/4, gamma = 1/2) step for step
  const SimulationResult ga = run(SimulationOptions::Method::GeneralizedAlpha, 1.0, 2e-4, t);
  const SimulationResult nm = run(SimulationOptions::Method::NewmarkBeta, 1.0, 2e-4, t);
  CHECK((ga.q - nm.q).cwiseAbs().maxCoeff() < 1e-12 * d0 * 1e3);
  // steps of h w = 1000 (far beyond the mode): from step 20 to step 40 its amplitude falls by the
  // spectral radius per step, which tends to rho_infinity as h w grows (0.516 and 0.828 at
  // h w = 1000 for 0.5 and 0.8, from the closed-form 3x3 amplification matrix); not at all at 1
  const Eigen::VectorXd t40 = linspace(0, 200.0, 3);
  auto per_step = [&](double rho) {
    const SimulationResult r = run(SimulationOptions::Method::GeneralizedAlpha, rho, 5.0, t40);
    return std::pow(std::hypot(r.q(2, 6), r.v(2, 6) / w) / std::hypot(r.q(1, 6), r.v(1, 6) / w), 1.0 / 20);
  };
  CHECK(per_step(1.0) == Approx(1.0).epsilon(1e-6));
  CHECK(per_step(0.5) == Approx(0.516).epsilon(0.01));
  CHECK(per_step(0.8) == Approx(0.828).epsilon(0.01));
  // rho_infinity = 0: gone within the 20 steps (down to the Newton tolerance's floor)
  const SimulationResult r0 = run(SimulationOptions::Method::GeneralizedAlpha, 0.0, 5.0, t40);
  CHECK(std::hypot(r0.q(1, 6), r0.v(1, 6) / w) < 1e-6 * d0);
  CHECK_THROWS_WITH(run(SimulationOptions::Method::GeneralizedAlpha, 1.5, 1e-3, t),
                    Catch::Contains("rho_infinity (generalized-alpha) must be in [0, 1], got 1.5"));
}

TEST_CASE("backlash events: the teeth separate at t = pi / (2 omega)", "[simulation][events]") {
  const double k = 2e4, I = 0.5, w = std::sqrt(k / I), b = 2e-4, d0 = 1e-3;
  const SmallDeformationModel sm = torsion_pendulum(k, b);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7), xd = Eigen::VectorXd::Zero(7);
  x[6] = d0;
  const PointToPointTrajectory hold(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), 1.0, AccelerationProfile::BangBang);
  for (auto method : {SimulationOptions::Method::CvodeBdf, SimulationOptions::Method::IdaBdf,
                      SimulationOptions::Method::RK4, SimulationOptions::Method::Erk, SimulationOptions::Method::Dirk}) {
    SimulationOptions opt;
    opt.method = method;
    opt.step = 1e-6;
    opt.backlash_events = true;
    const SimulationResult r = simulate_prescribed(sm, hold, x, xd, linspace(0, 0.02, 5), opt);
    INFO("method " << to_string(method));
    REQUIRE(r.events.size() >= 2);
    CHECK(r.events[0].joint == 1);
    CHECK_FALSE(r.events[0].contact());
    CHECK(r.events[0].t == Approx(M_PI / (2 * w)).epsilon(1e-5));
    // free flight across the gap 2b at the speed (d0 - b) w, then contact on the other side
    CHECK(r.events[1].contact());
    CHECK(r.events[1].t - r.events[0].t == Approx(2 * b / ((d0 - b) * w)).epsilon(1e-4));
  }
}

TEST_CASE("the seed arm under PD control: CVODE, RK4 and Newmark agree", "[simulation][seed]") {
  const SmallDeformationModel sm(load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf"));
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(6), q1 = Eigen::VectorXd::Constant(6, 0.5);
  auto traj = std::make_shared<PointToPointTrajectory>(q0, q1, 1.0, AccelerationProfile::SecondDegree);
  const Eigen::VectorXd x0 = static_deflection(sm, q0).q, xd0 = Eigen::VectorXd::Zero(sm.nx());
  const Eigen::VectorXd t = linspace(0, 0.2, 11);
  SimulationOptions cv;
  cv.method = SimulationOptions::Method::CvodeBdf;
  cv.rtol = 1e-9;
  cv.atol = 1e-12;
  PDController pd(sm, traj, true);
  const SimulationResult ref = simulate(sm, x0, xd0, t, &pd, cv);
  SimulationOptions rk;
  rk.method = SimulationOptions::Method::RK4;
  rk.step = 5e-5;
  const SimulationResult r4 = simulate(sm, x0, xd0, t, &pd, rk);
  SimulationOptions nm = rk;
  nm.method = SimulationOptions::Method::NewmarkBeta;
  nm.step = 5e-5;
  const SimulationResult rn = simulate(sm, x0, xd0, t, &pd, nm);
  const double scale = ref.q.cwiseAbs().maxCoeff();
  INFO("CVODE " << ref.stats.steps << " steps; RK4 " << r4.stats.steps << "; max |RK4 - CVODE| "
                << (r4.q - ref.q).cwiseAbs().maxCoeff() << ", |Newmark - CVODE| " << (rn.q - ref.q).cwiseAbs().maxCoeff());
  CHECK((r4.q - ref.q).cwiseAbs().maxCoeff() < 1e-7 * scale);
  CHECK((rn.q - ref.q).cwiseAbs().maxCoeff() < 1e-4 * scale);
  CHECK(ref.stats.jacobian_evals > 0);
  CHECK(ref.stats.steps < r4.stats.steps);
  // IDA on the residual form gives the same trajectory
  SimulationOptions ida = cv;
  ida.method = SimulationOptions::Method::IdaBdf;
  const SimulationResult ri = simulate(sm, x0, xd0, t, &pd, ida);
  CHECK((ri.q - ref.q).cwiseAbs().maxCoeff() < 1e-6 * scale);
  CHECK(ri.stats.jacobian_evals > 0);
  // the whole Newton system solved banded gives the same trajectory
  SimulationOptions band = cv;
  band.linear_solver = SimulationOptions::LinearSolver::Band;
  const SimulationResult rb = simulate(sm, x0, xd0, t, &pd, band);
  CHECK((rb.q - ref.q).cwiseAbs().maxCoeff() < 1e-6 * scale);
  // with the dense linear solver and difference-quotient Jacobians, the same trajectory
  SimulationOptions fd = cv;
  fd.jacobian = SimulationOptions::Jacobian::FiniteDifference;
  fd.linear_solver = SimulationOptions::LinearSolver::Dense;
  const SimulationResult rf = simulate(sm, x0, xd0, t, &pd, fd);
  CHECK((rf.q - ref.q).cwiseAbs().maxCoeff() < 1e-6 * scale);
  // KLU on the sparse Newton system, the same trajectory; it needs the autodiff Jacobian
  SimulationOptions klu = cv;
  klu.linear_solver = SimulationOptions::LinearSolver::Sparse;
  const SimulationResult rs = simulate(sm, x0, xd0, t, &pd, klu);
  CHECK((rs.q - ref.q).cwiseAbs().maxCoeff() < 1e-6 * scale);
  klu.jacobian = SimulationOptions::Jacobian::FiniteDifference;
  CHECK_THROWS_WITH(simulate(sm, x0, xd0, t, &pd, klu), Catch::Contains("autodiff"));
  // ARKODE: explicit (two tables) and diagonally implicit (block-banded and dense Newton systems,
  // and difference quotients), and CVODE with its order capped at 2, follow the reference
  struct A {
    SimulationOptions::Method method;
    const char* table;
    SimulationOptions::LinearSolver solver;
    SimulationOptions::Jacobian jacobian;
    int max_order;
  };
  using LSo = SimulationOptions::LinearSolver;
  using Jo = SimulationOptions::Jacobian;
  for (const A& a : {A{SimulationOptions::Method::Erk, "", LSo::ReducedBand, Jo::Autodiff, 0},
                     A{SimulationOptions::Method::Erk, "VERNER_8_5_6", LSo::ReducedBand, Jo::Autodiff, 0},
                     A{SimulationOptions::Method::Dirk, "", LSo::ReducedBand, Jo::Autodiff, 0},
                     A{SimulationOptions::Method::Dirk, "ARKODE_SDIRK_5_3_4", LSo::Dense, Jo::Autodiff, 0},
                     A{SimulationOptions::Method::Dirk, "", LSo::Dense, Jo::FiniteDifference, 0},
                     A{SimulationOptions::Method::CvodeBdf, "", LSo::ReducedBand, Jo::Autodiff, 2},
                     A{SimulationOptions::Method::Auto, "", LSo::ReducedBand, Jo::Autodiff, 0}}) {
    SimulationOptions o = cv;
    o.method = a.method;
    o.table = a.table;
    o.linear_solver = a.solver;
    o.jacobian = a.jacobian;
    o.max_order = a.max_order;
    const SimulationResult ra = simulate(sm, x0, xd0, t, &pd, o);
    INFO(ra.stats.method << " (" << to_string(a.solver) << ", " << to_string(a.jacobian) << ", max order " << a.max_order
                         << "): " << ra.stats.steps << " steps, max |q - CVODE| " << (ra.q - ref.q).cwiseAbs().maxCoeff());
    CHECK((ra.q - ref.q).cwiseAbs().maxCoeff() < 1e-6 * scale);
    CHECK(ra.stats.steps > 0);
    CHECK(ra.stats.rhs_evals > ra.stats.steps);
    if (a.method == SimulationOptions::Method::Dirk) {
      CHECK(ra.stats.nonlinear_iterations > 0);
      CHECK(ra.stats.linear_setups > 0);
    }
    if (a.method == SimulationOptions::Method::Erk) CHECK(ra.stats.jacobian_evals == 0);
    if (a.method != SimulationOptions::Method::Auto)
      CHECK(ra.stats.method.rfind(to_string(a.method), 0) == 0);
    else
      CHECK_FALSE(ra.stats.method_reason.empty());
  }
  CHECK(simulate(sm, x0, xd0, t, &pd, [] {
          SimulationOptions o;
          o.method = SimulationOptions::Method::Erk;
          return o;
        }()).stats.method == "erk DORMAND_PRINCE_7_4_5");
}

TEST_CASE("ARKODE and the new options reject what they cannot do, by name", "[simulation][errors]") {
  const SmallDeformationModel sm = torsion_pendulum(2e4);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(7), xd = Eigen::VectorXd::Zero(7);
  const PointToPointTrajectory hold(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), 1.0, AccelerationProfile::BangBang);
  SimulationOptions o;
  o.method = SimulationOptions::Method::Erk;
  o.table = "NO_SUCH_TABLE";
  CHECK_THROWS_WITH(simulate_prescribed(sm, hold, x, xd, linspace(0, 0.01, 3), o),
                    Catch::Contains("unknown ARKODE explicit (erk) table 'NO_SUCH_TABLE'") && Catch::Contains("VERNER"));
  o.table = "SDIRK_5_3_4";  // an implicit table for the explicit method
  CHECK_THROWS_AS(simulate_prescribed(sm, hold, x, xd, linspace(0, 0.01, 3), o), ArgumentError);
  o.method = SimulationOptions::Method::Dirk;
  CHECK_NOTHROW(simulate_prescribed(sm, hold, x, xd, linspace(0, 0.01, 3), o));
  o.table = "DORMAND_PRINCE_7_4_5";
  CHECK_THROWS_WITH(simulate_prescribed(sm, hold, x, xd, linspace(0, 0.01, 3), o),
                    Catch::Contains("implicit (dirk) table"));
  SimulationOptions c;
  c.method = SimulationOptions::Method::CvodeBdf;
  c.max_order = 6;
  CHECK_THROWS_WITH(simulate_prescribed(sm, hold, x, xd, linspace(0, 0.01, 3), c), Catch::Contains("max_order"));
  CHECK_THROWS_WITH(simulation_method_from_string("arkode"), Catch::Contains("erk, dirk"));
  CHECK(simulation_method_from_string("auto") == SimulationOptions::Method::Auto);
  CHECK(SimulationOptions().method == SimulationOptions::Method::Auto);
  // explicit ARKODE beyond its step budget: a SimulationError naming ARKODE and the table
  SimulationOptions e;
  e.method = SimulationOptions::Method::Erk;
  e.max_steps = 5;
  Eigen::VectorXd x1 = x;
  x1[6] = 1e-3;
  CHECK_THROWS_WITH(simulate_prescribed(sm, hold, x1, xd, linspace(0, 0.1, 2), e),
                    Catch::Contains("ARKODE (erk DORMAND_PRINCE_7_4_5) failed at t ="));
}

TEST_CASE("the block-banded Newton solver follows the dense one on a branched tree", "[simulation][solver]") {
  // base -> j1 -> {j2 -> j3, j4 -> j5 -> j6} (depth-first): the siblings j2 and j4 couple blocks two apart
  Model m;
  const int parent[] = {0, 0, 1, 2, 1, 4, 5};
  for (int i = 1; i <= 6; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(i % 3);
    const SE3 X(Eigen::AngleAxisd(0.2 * i, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                Eigen::Vector3d(0.25, i % 2 ? 0.05 : -0.05, 0.0));
    const int id = m.add_joint(parent[i], JointModelTpl<double>::make(JointType::Revolute, axis), X, "j" + std::to_string(i));
    m.append_body(id, Inertia(1.0 + 0.1 * i, Eigen::Vector3d(0.1, 0.01, 0), Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal()));
  }
  CompliantJointParams p = CompliantJointParams::isotropic(1e7, 1e3, 1e5, 1e2);
  p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
  p.gear_ratio = 50;
  const SmallDeformationModel sm(CompliantModel(m, std::vector<bool>(7, true), std::vector<CompliantJointParams>(7, p)));
  const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(6, 0.2), q1 = Eigen::VectorXd::Constant(6, 0.6);
  auto traj = std::make_shared<PointToPointTrajectory>(q0, q1, 0.1, AccelerationProfile::SecondDegree);
  PDController pd(sm, traj, true);
  pd.kp.setConstant(50.0);
  pd.kv.setConstant(2.0);
  pd.km.setConstant(1.0);
  const Eigen::VectorXd x0 = sm.undeformed_state(q0), xd0 = Eigen::VectorXd::Zero(sm.nx());
  const Eigen::VectorXd t = linspace(0, 0.1, 6);
  SimulationOptions blocks;  // the default: reduced, block-banded
  blocks.rtol = 1e-9;
  blocks.atol = 1e-12;
  SimulationOptions dense = blocks;
  dense.linear_solver = SimulationOptions::LinearSolver::Dense;
  const SimulationResult rb = simulate(sm, x0, xd0, t, &pd, blocks), rd = simulate(sm, x0, xd0, t, &pd, dense);
  const double scale = rd.q.cwiseAbs().maxCoeff(), moved = (rd.q.row(5) - rd.q.row(0)).cwiseAbs().maxCoeff();
  INFO("motion " << moved << "; block solver: " << rb.stats.steps << " steps, " << rb.stats.nonlinear_iterations << " Newton iterations, "
                        << rb.stats.nonlinear_convergence_failures << " convergence failures; dense: " << rd.stats.steps
                        << " steps; max |x_block - x_dense| = " << (rb.q - rd.q).cwiseAbs().maxCoeff());
  CHECK(moved > 0.1);
  CHECK((rb.q - rd.q).cwiseAbs().maxCoeff() < 1e-6 * scale);
  CHECK((rb.v - rd.v).cwiseAbs().maxCoeff() < 1e-5 * rd.v.cwiseAbs().maxCoeff());
  // an exact Newton matrix converges as fast as the dense one: no more failures, nearly the same work
  CHECK(rb.stats.nonlinear_convergence_failures <= rd.stats.nonlinear_convergence_failures + 1);
  CHECK(std::abs(rb.stats.steps - rd.stats.steps) <= rd.stats.steps / 10 + 2);
  CHECK(rb.stats.nonlinear_iterations <= rd.stats.nonlinear_iterations + rd.stats.nonlinear_iterations / 50 + 2);
}

TEST_CASE("simulation errors are named: NaN controller, too many steps, bad times", "[simulation][errors]") {
  const SmallDeformationModel sm = torsion_pendulum(2e4);
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(7, 1e-4), xd = Eigen::VectorXd::Zero(7);
  CallbackController nan_ctrl([](double t, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) {
    u = Eigen::VectorXd::Constant(1, t > 0.01 ? std::nan("") : 0.0);
  });
  for (auto method : {SimulationOptions::Method::CvodeBdf, SimulationOptions::Method::IdaBdf,
                      SimulationOptions::Method::RK4, SimulationOptions::Method::Erk, SimulationOptions::Method::Dirk,
                      SimulationOptions::Method::Auto}) {
    SimulationOptions opt;
    opt.method = method;
    INFO("method " << to_string(method));
    CHECK_THROWS_WITH(simulate(sm, x, xd, linspace(0, 0.05, 3), &nan_ctrl, opt),
                      Catch::Contains("controller") && Catch::Contains("non-finite") && Catch::Contains("t = 0.01"));
  }
  CallbackController zero([](double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) {
    u = Eigen::VectorXd::Zero(1);
  });
  SimulationOptions few;
  few.method = SimulationOptions::Method::CvodeBdf;
  few.max_steps = 5;
  CHECK_THROWS_WITH(simulate(sm, x, xd, linspace(0, 1.0, 3), &zero, few),
                    Catch::Contains("CV_TOO_MUCH_WORK") && Catch::Contains("t = "));
  few.method = SimulationOptions::Method::Dirk;
  CHECK_THROWS_WITH(simulate(sm, x, xd, linspace(0, 1.0, 3), &zero, few),
                    Catch::Contains("ARKODE (dirk ARK436L2SA_DIRK_6_3_4) failed") && Catch::Contains("ARK_TOO_MUCH_WORK"));
  few.method = SimulationOptions::Method::IdaBdf;
  CHECK_THROWS_WITH(simulate(sm, x, xd, linspace(0, 1.0, 3), &zero, few),
                    Catch::Contains("IDA_TOO_MUCH_WORK") && Catch::Contains("t = "));
  CHECK_THROWS_AS(simulate(sm, x, xd, Eigen::Vector2d(1.0, 0.5), &zero), ArgumentError);
  CHECK_THROWS_AS(simulate(sm, Eigen::VectorXd::Zero(3), xd, Eigen::Vector2d(0, 1), &zero), ArgumentError);
}

TEST_CASE("computed-torque control tracks far better than the seed's PD law", "[simulation][controller]") {
  const SmallDeformationModel sm(load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf"));
  const Eigen::VectorXd q0 = (Eigen::VectorXd(6) << 0.0, -0.6, 1.2, 0.0, 0.5, 0.0).finished();
  auto traj = std::make_shared<PointToPointTrajectory>(q0, q0 + Eigen::VectorXd::Constant(6, 0.5), 1.0,
                                                       AccelerationProfile::SecondDegree);
  const Eigen::VectorXd x0 = static_deflection(sm, q0).q, xd0 = Eigen::VectorXd::Zero(sm.nx());
  const Eigen::VectorXd t = linspace(0, 1.0, 21);
  SimulationOptions opt;
  opt.rtol = 1e-7;
  opt.atol = 1e-10;
  auto tracking = [&](Controller& c) {
    const SimulationResult r = simulate(sm, x0, xd0, t, &c, opt);
    double e = 0;
    for (int k = 0; k < t.size(); ++k) e = std::max(e, (motor_side(r.q.row(k).transpose()) - (*traj)(t[k]).q).cwiseAbs().maxCoeff());
    return e;
  };
  ComputedTorqueController ct(sm, traj, 400.0, 40.0);
  PDController pd(sm, traj, true);
  const double e_ct = tracking(ct), e_pd = tracking(pd);
  INFO("max motor-angle tracking error: computed torque " << e_ct << " rad, PD " << e_pd << " rad");
  CHECK(e_ct < 2e-3);
  CHECK(e_ct < 0.05 * e_pd);
}

// ---- the exact (finite-rotation) model -----------------------------------------------------------

TEST_CASE("configuration_rate is the derivative of integrate", "[simulation][exact]") {
  const CompliantModel cm = load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  std::mt19937 rng(3);
  const Eigen::VectorXd q = random_configuration(cm.augmented, rng);
  std::normal_distribution<double> g;
  Eigen::VectorXd v(cm.nv());
  for (int k = 0; k < cm.nv(); ++k) v[k] = g(rng);
  const double h = 1e-6;
  const Eigen::VectorXd fd = (integrate(cm.augmented, q, h * v) - integrate(cm.augmented, q, -h * v)) / (2 * h);
  CHECK((configuration_rate<double>(cm.augmented, q, v) - fd).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("the exact model simulated undamped keeps its energy, RK4 and CVODE agree", "[simulation][exact]") {
  const SmallDeformationModel sm(flexdyn_test::undamped_seed_arm());
  const CompliantModel& cm = sm.compliant;
  Eigen::VectorXd q0(6);
  q0 << 0.0, -0.6, 1.2, 0.0, 0.5, 0.0;
  // released from the undeformed arm under gravity, motors off: the springs ring
  Eigen::VectorXd q, v;
  small_to_exact_state(sm, sm.undeformed_state(q0), Eigen::VectorXd::Zero(sm.nx()), q, v);
  CallbackController off([](double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) {
    u = Eigen::VectorXd::Zero(6);
  });
  const Eigen::VectorXd t = linspace(0, 0.05, 26);
  SimulationOptions cv;
  cv.rtol = 1e-10;
  cv.atol = 1e-12;
  const SimulationResult r = simulate(sm.compliant, q, v, t, &off, cv);
  const flexdyn_test::EnergyDrift e = flexdyn_test::energy_drift(cm, r);
  INFO("CVODE " << r.stats.steps << " steps; max kinetic energy " << e.kinetic << " J, energy drift " << e.drift << " J");
  CHECK(e.kinetic > 1e-4);
  CHECK(e.drift < 1e-6 * e.kinetic);
  // quaternions stay unit (projection)
  CHECK_NOTHROW(check_configuration(cm.augmented, r.q.row(t.size() - 1).transpose(), "test"));
  SimulationOptions rk;
  rk.method = SimulationOptions::Method::RK4;
  rk.step = 1e-5;
  const SimulationResult r4 = simulate(sm.compliant, q, v, t, &off, rk);
  INFO("max |q_rk4 - q_cvode| " << (r4.q - r.q).cwiseAbs().maxCoeff());
  CHECK((r4.q - r.q).cwiseAbs().maxCoeff() < 1e-8);
  // ARKODE (no projection inside: the quaternions are normalised at the outputs) keeps the
  // energy and follows CVODE
  for (auto method : {SimulationOptions::Method::Erk, SimulationOptions::Method::Dirk}) {
    SimulationOptions ao = cv;
    ao.method = method;
    const SimulationResult ra = simulate(sm.compliant, q, v, t, &off, ao);
    const flexdyn_test::EnergyDrift ea = flexdyn_test::energy_drift(cm, ra);
    INFO(ra.stats.method << ": " << ra.stats.steps << " steps, energy drift " << ea.drift << " J, max |q - q_cvode| "
                         << (ra.q - r.q).cwiseAbs().maxCoeff());
    CHECK(ea.drift < 1e-6 * e.kinetic);
    CHECK((ra.q - r.q).cwiseAbs().maxCoeff() < 1e-8);
    CHECK_NOTHROW(check_configuration(cm.augmented, ra.q.row(t.size() - 1).transpose(), "test"));
  }
}

TEST_CASE("exact and small-deformation simulations of the seed arm agree to the deformations' order", "[simulation][exact]") {
  const SmallDeformationModel sm(load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf"));
  Eigen::VectorXd q0(6);
  q0 << 0.0, -0.6, 1.2, 0.0, 0.5, 0.0;
  auto traj = std::make_shared<PointToPointTrajectory>(q0, (q0.array() + 0.5).matrix(), 0.3, AccelerationProfile::SecondDegree);
  PDController pd(sm, traj, true, true);
  const Eigen::VectorXd x0 = static_deflection(sm, q0).q, xd0 = Eigen::VectorXd::Zero(sm.nx());
  const Eigen::VectorXd t = linspace(0, 0.3, 31);
  SimulationOptions opt;
  opt.rtol = 1e-9;
  opt.atol = 1e-12;
  const SimulationResult rs = simulate(sm, x0, xd0, t, &pd, opt);
  Eigen::VectorXd q, v;
  small_to_exact_state(sm, x0, xd0, q, v);
  PDController pd_exact(sm.compliant, traj, true, true);
  const SimulationResult re = simulate(sm.compliant, q, v, t, &pd_exact, opt);
  double dq = 0, ddef = 0, def = 0;
  for (int k = 0; k < t.size(); ++k) {
    Eigen::VectorXd x, xd;
    exact_to_small_state(sm, re.q.row(k).transpose(), re.v.row(k).transpose(), x, xd);
    for (int i = 0; i < 6; ++i) {
      dq = std::max(dq, std::abs(x[7 * i] - rs.q(k, 7 * i)));
      for (int c = 1; c < 7; ++c) {
        ddef = std::max(ddef, std::abs(x[7 * i + c] - rs.q(k, 7 * i + c)));
        def = std::max(def, std::abs(rs.q(k, 7 * i + c)));
      }
    }
  }
  INFO("motor angles differ by " << dq << " rad; deformations by " << ddef << " of " << def << "; exact run "
                                 << re.stats.steps << " steps, small " << rs.stats.steps);
  CHECK((rs.q.col(0).tail(1) - rs.q.col(0).head(1)).cwiseAbs().maxCoeff() > 0.4);  // the arm moved
  // the small mode drops terms of second order in the deformations (relative 0.84 s, README); here
  // s ~ 7.5e-3: the deformations agree to 0.5 %, the motor angles to a tenth of the deformations
  CHECK(ddef < 0.02 * def);
  CHECK(dq < 0.1 * def);
}

TEST_CASE("backlash events of the exact model match the free-rotor closed form", "[simulation][exact][events]") {
  // the torsion pendulum with its rotor free: the twist oscillates at w^2 = k (1/I + 1/(N^2 I_a))
  // against the gap edge, so the teeth separate at pi / (2 w) and meet after the flight 2b / ((d0 - b) w)
  const double k = 2e4, I = 0.5, Ia = 0.01, N = 10, b = 2e-4, d0 = 1e-3;
  const double w = std::sqrt(k * (1 / I + 1 / (N * N * Ia)));
  const SmallDeformationModel sm = torsion_pendulum(k, b);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7), xd = Eigen::VectorXd::Zero(7), q, v;
  x[6] = d0;
  small_to_exact_state(sm, x, xd, q, v);
  CallbackController off([](double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) {
    u = Eigen::VectorXd::Zero(1);
  });
  for (auto method : {SimulationOptions::Method::CvodeBdf, SimulationOptions::Method::RK4}) {
    SimulationOptions opt;
    opt.method = method;
    opt.step = 1e-6;
    opt.rtol = 1e-10;
    opt.atol = 1e-14;
    opt.backlash_events = true;
    const SimulationResult r = simulate(sm.compliant, q, v, linspace(0, 0.02, 5), &off, opt);
    const SimulationResult rs = simulate(sm, x, xd, linspace(0, 0.02, 5), &off, opt);  // the small model
    REQUIRE(r.events.size() >= 2);
    REQUIRE(rs.events.size() >= 2);
    INFO("method " << int(method) << ": separation at " << r.events[0].t << " s (closed form " << M_PI / (2 * w)
                   << "), flight " << r.events[1].t - r.events[0].t << " s (closed form " << 2 * b / ((d0 - b) * w)
                   << "); small model " << rs.events[0].t << " s");
    CHECK(r.events[0].joint == 1);
    CHECK_FALSE(r.events[0].contact());
    CHECK(r.events[0].t == Approx(M_PI / (2 * w)).epsilon(1e-5));
    CHECK(r.events[1].contact());
    CHECK(r.events[1].t - r.events[0].t == Approx(2 * b / ((d0 - b) * w)).epsilon(1e-4));
    CHECK(rs.events[0].t == Approx(r.events[0].t).epsilon(1e-4));
  }
}

TEST_CASE("simulate on the exact model rejects what it cannot integrate", "[simulation][exact][errors]") {
  const SmallDeformationModel sm(load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf"));
  Eigen::VectorXd q, v;
  small_to_exact_state(sm, sm.undeformed_state(Eigen::VectorXd::Zero(6)), Eigen::VectorXd::Zero(sm.nx()), q, v);
  CallbackController off([](double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) {
    u = Eigen::VectorXd::Zero(6);
  });
  SimulationOptions nm;
  nm.method = SimulationOptions::Method::NewmarkBeta;
  CHECK_THROWS_WITH(simulate(sm.compliant, q, v, linspace(0, 0.01, 3), &off, nm), Catch::Contains("Newmark"));
  SimulationOptions ida;
  ida.method = SimulationOptions::Method::IdaBdf;
  CHECK_THROWS_WITH(simulate(sm.compliant, q, v, linspace(0, 0.01, 3), &off, ida), Catch::Contains("IDA"));
  Eigen::VectorXd bad = q;
  bad[sm.compliant.augmented.joints[sm.compliant.link_joint[2]].idx_q + 6] = 2.0;  // a quaternion of norm > 1
  CHECK_THROWS_AS(simulate(sm.compliant, bad, v, linspace(0, 0.01, 3), &off), ArgumentError);
  CHECK_THROWS_WITH(simulate(sm.compliant, q, v.head(3), linspace(0, 0.01, 3), &off), Catch::Contains("v0"));
}

TEST_CASE("method auto reads the start spectrum: the closed-form radius, explicit when not stiff", "[simulation][auto]") {
  // the pendulum's fastest modes are its link's translations on the 1e8 N/m spring: omega = sqrt(1e8 / 2)
  const SmallDeformationModel sm = torsion_pendulum(2e4);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7), xd = Eigen::VectorXd::Zero(7);
  x[6] = 1e-3;
  const PointToPointTrajectory hold(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), 1.0, AccelerationProfile::BangBang);
  SimulationOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-14;
  const SimulationResult r = simulate_prescribed(sm, hold, x, xd, linspace(0, 0.1, 11), o);
  INFO(r.stats.method_reason);
  CHECK(r.stats.spectral_radius == Approx(std::sqrt(1e8 / 2)).epsilon(0.02));
  CHECK(std::abs(r.stats.damping_ratio) < 0.02);  // undamped
  CHECK(r.stats.method == "erk DORMAND_PRINCE_7_4_5");  // 0.1 s of a 7 krad/s mode at rtol 1e-10: ~1300 evaluations
  CHECK(r.stats.method_reason.find("spectral radius") != std::string::npos);
  // an explicit choice is not explained
  o.method = SimulationOptions::Method::CvodeBdf;
  CHECK(simulate_prescribed(sm, hold, x, xd, linspace(0, 0.1, 3), o).stats.method_reason.empty());
}

TEST_CASE("method auto: lightly damped and stiff gives dirk, well damped and stiff gives cvode", "[simulation][auto]") {
  const PointToPointTrajectory hold(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), 1.0, AccelerationProfile::BangBang);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7), xd = Eigen::VectorXd::Zero(7);
  x[6] = 1e-3;
  SimulationOptions o;
  o.rtol = 1e-3;
  o.atol = 1e-9;
  const double w = std::sqrt(1e8 / 2);
  for (double zeta : {0.02, 0.8}) {
    // damping of every component, so that the translational modes (the fastest) get damping ratio zeta
    Model m;
    m.gravity.setZero();
    const int id = m.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()), SE3(), "j1");
    m.append_body(id, Inertia(2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, 0.4, 0.5).asDiagonal()));
    CompliantJointParams p = CompliantJointParams::isotropic(1e8, 2 * zeta * w * 2.0, 1e6, 2 * zeta * std::sqrt(1e6 * 0.5));
    p.K_r(2, 2) = 2e4;
    p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
    p.gear_ratio = 10;
    const SmallDeformationModel sm(CompliantModel(m, {false, true}, {CompliantJointParams(), p}));
    const SimulationResult r = simulate_prescribed(sm, hold, x, xd, linspace(0, 2.0, 11), o);
    INFO("zeta " << zeta << ": " << r.stats.method_reason);
    CHECK(r.stats.spectral_radius == Approx(w).epsilon(0.05));
    CHECK(r.stats.damping_ratio == Approx(zeta).margin(0.05));
    CHECK(r.stats.method.rfind(zeta < 0.3 ? "dirk" : "cvode", 0) == 0);
  }
}

TEST_CASE("tool_tolerance bounds the tool's error, and per-entry tolerances are checked", "[simulation][tolerances]") {
  const SmallDeformationModel sm(load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf"));
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(6), q1 = Eigen::VectorXd::Constant(6, 0.5);
  auto traj = std::make_shared<PointToPointTrajectory>(q0, q1, 0.3, AccelerationProfile::SecondDegree);
  const Eigen::VectorXd x0 = static_deflection(sm, q0).q, xd0 = Eigen::VectorXd::Zero(sm.nx());
  const Eigen::VectorXd t = linspace(0, 0.3, 61);
  PDController pd(sm, traj, true);
  SimulationOptions ref_opt;
  ref_opt.method = SimulationOptions::Method::CvodeBdf;
  ref_opt.rtol = 1e-11;
  ref_opt.atol = 1e-15;
  const SimulationResult ref = simulate(sm, x0, xd0, t, &pd, ref_opt);
  auto tool_error = [&](const SimulationResult& r) {
    double e = 0;
    Eigen::VectorXd qa, va, qb, vb;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(sm.nx());
    for (int k = 0; k < t.size(); ++k) {
      small_to_exact_state(sm, r.q.row(k).transpose(), zero, qa, va);
      small_to_exact_state(sm, ref.q.row(k).transpose(), zero, qb, vb);
      e = std::max(e, (end_effector_error(sm.compliant, qa, "tool").actual.p -
                       end_effector_error(sm.compliant, qb, "tool").actual.p).norm());
    }
    return e;
  };
  long steps_loose = 0;
  for (double tau : {1e-4, 1e-6}) {
    SimulationOptions o;
    o.method = SimulationOptions::Method::Dirk;
    o.tool_tolerance = tau;
    o.rtol = 1;   // ignored with a tool tolerance
    o.atol = 1;
    const SimulationResult r = simulate(sm, x0, xd0, t, &pd, o);
    const double e = tool_error(r);
    INFO("tool_tolerance " << tau << " m: tool error " << e << " m, " << r.stats.steps << " steps");
    CHECK(e < tau);
    if (tau == 1e-4) steps_loose = r.stats.steps;
    else CHECK(r.stats.steps > steps_loose);
  }
  SimulationOptions bad;
  bad.tool_tolerance = 1e-6;
  bad.tool_frame = "no_such_frame";
  CHECK_THROWS_WITH(simulate(sm, x0, xd0, t, &pd, bad), Catch::Contains("no frame named 'no_such_frame'"));
  bad.tool_frame = "";
  bad.tool_tolerance = -1;
  CHECK_THROWS_WITH(simulate(sm, x0, xd0, t, &pd, bad), Catch::Contains("tool_tolerance must be >= 0"));
  // per-entry tolerances: the model's sizes, positive
  SimulationOptions pe;
  pe.atol_q = Eigen::VectorXd::Constant(sm.nx(), 1e-8);
  pe.atol_v = Eigen::VectorXd::Constant(3, 1e-8);
  CHECK_THROWS_WITH(simulate(sm, x0, xd0, t, &pd, pe), Catch::Contains("atol_q and atol_v need the model's 42 and 42"));
  pe.atol_v = Eigen::VectorXd::Constant(sm.nx(), 1e-8);
  pe.atol_v[5] = 0;
  CHECK_THROWS_WITH(simulate(sm, x0, xd0, t, &pd, pe), Catch::Contains("atol_v[5] must be a positive"));
  // loosening the deformations' tolerances (entries 1..6 of every joint) takes fewer steps
  pe.method = SimulationOptions::Method::CvodeBdf;
  pe.rtol = 1e-8;
  pe.atol_v[5] = 1e-8;
  const long tight = simulate(sm, x0, xd0, t, &pd, pe).stats.steps;
  for (int i = 0; i < 6; ++i)
    for (int c = 1; c < 7; ++c) pe.atol_q[7 * i + c] = pe.atol_v[7 * i + c] = 1e-5;
  const long loose = simulate(sm, x0, xd0, t, &pd, pe).stats.steps;
  INFO("steps with every tolerance 1e-8: " << tight << ", with the deformations' 1e-5: " << loose);
  CHECK(loose < tight);
}
