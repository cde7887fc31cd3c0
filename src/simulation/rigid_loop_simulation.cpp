// simulate() of rigid closed loops (closed_chain/constrained_dynamics.hpp) on the tree
// coordinates y = [q; v]: the constrained forward dynamics with projection onto the constraints
// after every step (options.project) or Baumgarte terms (options.loop), or, with IDA, the
// index-2 stabilised DAE. The controller's u are generalized forces on the tree coordinates.
#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/algorithm/rnea.hpp"
#include "flexdyn/closed_chain/constrained_dynamics.hpp"
#include "flexdyn/simulation/simulate.hpp"
#include "integrators/ode.hpp"

namespace flexdyn {
namespace detail {
namespace {

/// How closely CVODE's projection holds the constraints: LoopOptions::tolerance, or a tenth of the
/// integration tolerances when they are tighter. A projection that leaves |phi| at the size of the
/// local error tolerance feeds the error test noise of that size (the projected and unprojected
/// steps alternate as |phi| crosses the threshold), the test keeps failing and the step size
/// collapses to zero (CVODE then reports CV_ILL_INPUT, "tout too far back").
double projection_tolerance(const SimulationOptions& o) {
  if (o.method != SimulationOptions::Method::CvodeBdf) return o.loop.tolerance;
  return std::min(o.loop.tolerance, 0.1 * std::min(o.rtol, o.atol));
}

/// The round-off floor of |phi| at q: 10 eps (1 + the largest distance of a loop-joint frame from
/// the world origin), the closest the projection can hold the constraints in double precision.
double constraint_floor(const RigidLoopModel& m, const Eigen::VectorXd& q) {
  Data td(m.tree);
  forward_kinematics(m.tree, td, q);
  double size = 0;
  for (const LoopClosure& lc : m.loops)
    for (int f : {lc.frame_a, lc.frame_b}) size = std::max(size, update_frame_placement(m.tree, td, f).p.norm());
  return 10 * std::numeric_limits<double>::epsilon() * (1 + size);
}

class RigidLoopOde : public ModelOde {
 public:
  RigidLoopOde(const RigidLoopModel& m, Controller* c, const SimulationOptions& o)
      : m_(m), d_(m), ctrl_(c), o_(o), n_(m.nv()) {
    for (int k = 0; k < n_; ++k) {
      positions.push_back(k);
      rates.push_back(n_ + k);
    }
    o_.loop.tolerance = projection_tolerance(o);
  }
  int size() const override { return 2 * n_; }
  int nq() const override { return n_; }
  int nv() const override { return n_; }
  int nu() const override { return n_; }
  int lower_bandwidth() const override { return size() - 1; }
  int upper_bandwidth() const override { return size() - 1; }
  bool has_projection() const override { return o_.project; }
  void project(double, Eigen::VectorXd& y) override {
    Eigen::VectorXd q = y.head(n_), v = y.tail(n_);
    project_to_constraints(m_, d_, q, v, o_.loop);
    y << q, v;
  }
  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& f) override {
    inputs(t, y);
    const Eigen::VectorXd& a = constrained_forward_dynamics(m_, d_, q_, v_, u_, o_.loop);
    f.resize(2 * n_);
    f << v_, a;
    if (!f.allFinite()) throw SimulationError("the rigid-loop dynamics are not finite at " + state_summary(t, y));
  }
  void band_jacobian(double t, const Eigen::VectorXd& y, const std::function<void(int, int, double)>& put) override {
    central_difference_jacobian(*this, t, y, put);  // the dynamics go through decompositions
  }
  void inputs(double t, const Eigen::VectorXd& y) override {
    q_ = y.head(n_);
    v_ = y.tail(n_);
    controller_inputs(ctrl_, t, q_, v_, n_, u_);
  }

 private:
  const RigidLoopModel& m_;
  RigidLoopData d_;
  Controller* ctrl_;
  SimulationOptions o_;
  int n_;
};

/// The rigid loop as an index-2 stabilized DAE (Gear-Gupta-Leimkuhler) on the independent
/// constraint rows s (chosen once, at the initial configuration, by a rank-revealing QR):
///   q' = v + J_s^T mu,   rnea(q, v, v') + D v = tau + J_s^T lambda,   J_s v = 0,   phi_s(q) = 0,
/// (rnea with the rotors' armature, D = diag(m.rotor_damping)),
/// y = [q, v, lambda, mu]; lambda and mu are algebraic (left out of IDA's error test).
class RigidLoopDae : public Dae {
 public:
  RigidLoopDae(const RigidLoopModel& m, Controller* c, const SimulationOptions& o, const Eigen::VectorXd& q0)
      : m_(m), d_(m), td_(m.tree), ctrl_(c), o_(o), n_(m.nv()) {
    const Eigen::MatrixXd& J = loop_jacobian(m, d_, q0);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J.transpose());
    qr.setThreshold(o.loop.rank_tolerance);
    for (Eigen::Index k = 0; k < qr.rank(); ++k) rows_.push_back(static_cast<int>(qr.colsPermutation().indices()[k]));
    std::sort(rows_.begin(), rows_.end());
    m_rows_ = static_cast<int>(rows_.size());
  }
  int size() const override { return 2 * n_ + 2 * m_rows_; }

  void residual(double t, const Eigen::VectorXd& y, const Eigen::VectorXd& yp, Eigen::VectorXd& r) override {
    const Eigen::VectorXd q = y.head(n_), v = y.segment(n_, n_);
    const Eigen::VectorXd lambda = y.segment(2 * n_, m_rows_), mu = y.tail(m_rows_);
    Eigen::MatrixXd J;
    const Eigen::VectorXd phi = loop_residual(m_, d_, q, &J);
    const Eigen::MatrixXd Js = select(J);
    controller_inputs(ctrl_, t, q, v, n_, tau_);
    r.resize(size());
    r.head(n_) = yp.head(n_) - v - Js.transpose() * mu;
    r.segment(n_, n_) = rnea(m_.tree, td_, q, v, Eigen::VectorXd(yp.segment(n_, n_))) +
                        m_.rotor_damping.cwiseProduct(v) - tau_ - Js.transpose() * lambda;
    r.segment(2 * n_, m_rows_) = Js * v;
    for (int k = 0; k < m_rows_; ++k) r[2 * n_ + m_rows_ + k] = phi[rows_[static_cast<std::size_t>(k)]];
  }

  /// y'(t0) = [v0, a0, 0, 0], a0 from the constrained dynamics that initial_state solved.
  Eigen::VectorXd initial_rates(double, const Eigen::VectorXd& y0) override {
    Eigen::VectorXd yp = Eigen::VectorXd::Zero(size());
    yp.head(n_) = y0.segment(n_, n_);
    yp.segment(n_, n_) = a0_;
    return yp;
  }

  /// y0 = [q0, v0, lambda0, 0] with lambda0 the multipliers of the selected rows.
  Eigen::VectorXd initial_state(double t0, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    controller_inputs(ctrl_, t0, q, v, n_, tau_);
    LoopOptions plain = o_.loop;
    plain.baumgarte_alpha = plain.baumgarte_beta = 0;
    a0_ = constrained_forward_dynamics(m_, d_, q, v, tau_, plain);
    // J^T lambda_full = J_s^T lambda_s: least squares on the selected rows
    const Eigen::MatrixXd J = loop_jacobian(m_, d_, q);
    const Eigen::MatrixXd Js = select(J);
    const Eigen::VectorXd f = J.transpose() * d_.lambda;
    Eigen::VectorXd y0 = Eigen::VectorXd::Zero(size());
    y0.head(n_) = q;
    y0.segment(n_, n_) = v;
    y0.segment(2 * n_, m_rows_) = Js.transpose().colPivHouseholderQr().solve(f);
    return y0;
  }

  /// The first step: BDF1's local error in q, h^2/2 |q''| = h^2/2 |a0| (WRMS), half the tolerance.
  /// IDA's own first step, 0.5 / |y'(t0)|_WRMS, is first order in h, so about atol / |a0| (5e-13 s
  /// for the four-bar at atol = 1e-11): there the GGL multiplier mu, (q' - v) / J_s^T, picks up
  /// the round-off of q over h (1e-16 / 5e-13), beyond its tolerance, every Newton iteration fails
  /// and IDA gives up at t0 with IDA_CONV_FAIL.
  double initial_step(double, const Eigen::VectorXd& y0, const Eigen::VectorXd& yp0,
                      const SimulationOptions& opt) const override {
    const Eigen::VectorXd atol = absolute_tolerances(opt);
    double s = 0;
    for (int k = 0; k < n_; ++k) {
      const double w = yp0[n_ + k] / (opt.rtol * std::abs(y0[k]) + atol[k]);
      s += w * w;
    }
    const double a_wrms = std::sqrt(s / n_);
    return a_wrms > 0 && std::isfinite(a_wrms) ? 1 / std::sqrt(a_wrms) : 0.0;
  }

  /// The multipliers are algebraic: their tolerance only bounds the Newton iterations.
  Eigen::VectorXd absolute_tolerances(const SimulationOptions& opt) const override {
    Eigen::VectorXd a = Eigen::VectorXd::Constant(size(), opt.atol);
    if (opt.rate_atol > 0) a.segment(n_, n_).setConstant(opt.rate_atol);
    if (opt.atol_q.size() == n_) a.head(n_) = opt.atol_q;
    if (opt.atol_v.size() == n_) a.segment(n_, n_) = opt.atol_v;
    a.tail(2 * m_rows_).setConstant(1e-3);
    return a;
  }

  Eigen::VectorXd differential() const override {
    Eigen::VectorXd id = Eigen::VectorXd::Zero(size());
    id.head(2 * n_).setOnes();
    return id;
  }

 private:
  Eigen::MatrixXd select(const Eigen::MatrixXd& J) const {
    Eigen::MatrixXd Js(m_rows_, J.cols());
    for (int k = 0; k < m_rows_; ++k) Js.row(k) = J.row(rows_[static_cast<std::size_t>(k)]);
    return Js;
  }
  const RigidLoopModel& m_;
  RigidLoopData d_;
  Data td_;
  Controller* ctrl_;
  SimulationOptions o_;
  int n_, m_rows_ = 0;
  std::vector<int> rows_;
  Eigen::VectorXd tau_, a0_;
};

}  // namespace
}  // namespace detail

SimulationResult simulate(const RigidLoopModel& m, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                          const Eigen::VectorXd& t_out, Controller* controller, const SimulationOptions& options) {
  const char* fn = "simulate";
  detail::check_controller(controller, &m, "RigidLoopModel", fn);
  detail::check_size<double>(q0, m.nq(), "q0", fn);
  detail::check_size<double>(v0, m.nv(), "v0", fn);
  if (!q0.allFinite() || !v0.allFinite()) throw ArgumentError(std::string(fn) + ": q0 or v0 has non-finite entries");
  if (options.backlash_events) throw ArgumentError(std::string(fn) + ": rigid loops have no backlash events");
  SimulationOptions opt = options;
  if (opt.method == SimulationOptions::Method::Auto) opt.method = SimulationOptions::Method::CvodeBdf;  // docs/simulation.md
  opt.jacobian = SimulationOptions::Jacobian::FiniteDifference;  // the solvers' own difference quotients
  if (opt.linear_solver == SimulationOptions::LinearSolver::ReducedBand) opt.linear_solver = SimulationOptions::LinearSolver::Dense;
  if (opt.method != SimulationOptions::Method::IdaBdf) {
    if (opt.project && m.nc() > 0 && opt.method == SimulationOptions::Method::CvodeBdf) {
      const double need = detail::projection_tolerance(opt), floor = detail::constraint_floor(m, q0);
      if (need < floor) {
        std::ostringstream os;
        os.precision(3);
        os << fn << ": rtol = " << opt.rtol << " and atol = " << opt.atol
           << " are too tight for CVODE with projection on this rigid loop: the projection after every step must "
              "hold the loop constraints to a tenth of them, |phi| <= "
           << need << ", but double precision resolves them only to about " << floor
           << " here (10 eps times the size of the mechanism); use rtol and atol >= " << 10 * floor
           << ", or method='rk4' or 'ida'";
        throw ArgumentError(os.str());
      }
    }
    detail::RigidLoopOde ode(m, controller, opt);
    Eigen::VectorXd y0(2 * m.nv());
    y0 << q0, v0;
    if (opt.project) ode.project(t_out.size() ? t_out[0] : 0.0, y0);
    return detail::run_simulation(ode, y0, t_out, opt, fn);
  }
  // the DAE: the integrator enforces the constraints itself (no projection, no Baumgarte)
  detail::check_request(t_out, opt, fn);
  const int n = m.nv();
  if (opt.tool_tolerance > 0) detail::refuse_tool_tolerance(fn);
  detail::check_state_tolerances(opt, n, n, fn);
  RigidLoopData ld(m);
  Eigen::VectorXd q = q0, v = v0;
  project_to_constraints(m, ld, q, v, opt.loop);
  detail::RigidLoopDae dae(m, controller, opt, q);
  SimulationResult res;
  const Eigen::Index K = t_out.size();
  res.t = t_out;
  res.q.resize(K, n);
  res.v.resize(K, n);
  res.u.resize(K, n);
  Eigen::VectorXd u;
  auto out = [&](int k, double t, const Eigen::VectorXd& y) {  // y = [q, v, ...]
    res.q.row(k) = y.head(n).transpose();
    res.v.row(k) = y.segment(n, n).transpose();
    detail::controller_inputs(controller, t, y.head(n), y.segment(n, n), n, u);
    res.u.row(k) = u.transpose();
  };
  opt.linear_solver = SimulationOptions::LinearSolver::Dense;
  std::vector<std::pair<double, int>> ev;
  const auto t0 = std::chrono::steady_clock::now();
  res.stats.method = "ida";
  detail::with_controller_errors(
      [&] { detail::integrate_ida_dae(dae, dae.initial_state(t_out[0], q, v), t_out, opt, out, ev, res.stats); });
  res.stats.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace flexdyn
