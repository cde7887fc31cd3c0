// simulate() and simulate_prescribed(): the small-deformation arm as a
// first-order system with interleaved per-joint blocks [x_i (7), xd_i (7)], so
// that its Jacobian is block-banded (a joint's accelerations depend on its own
// spring, its parent's, its children's and its siblings').
#include "flexdyn/simulation/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "flexdyn/small_deformation/dynamics.hpp"
#include "integrators/ode.hpp"

namespace flexdyn {

SimulationOptions::Method simulation_method_from_string(const std::string& s) {
  if (s == "cvode" || s == "cvode_bdf" || s == "bdf") return SimulationOptions::Method::CvodeBdf;
  if (s == "ida") return SimulationOptions::Method::IdaBdf;
  if (s == "rk4") return SimulationOptions::Method::RK4;
  if (s == "newmark" || s == "newmark_beta") return SimulationOptions::Method::NewmarkBeta;
  throw ArgumentError("unknown integration method '" + s + "' (cvode, ida, rk4, newmark)");
}

namespace detail {

std::string state_summary(double t, const Eigen::VectorXd& y) {
  std::ostringstream os;
  os << "t = " << t << " s, max |y| = " << (y.size() ? y.cwiseAbs().maxCoeff() : 0.0);
  if (!y.allFinite()) os << " (the state has non-finite entries)";
  return os.str();
}

void check_request(const Eigen::VectorXd& t_out, const SimulationOptions& opt, const char* fn) {
  const std::string f(fn);
  if (t_out.size() < 2) throw ArgumentError(f + ": t_out needs the start time and at least one output time");
  for (Eigen::Index k = 1; k < t_out.size(); ++k)
    if (!(t_out[k] > t_out[k - 1]))
      throw ArgumentError(f + ": output times must increase strictly (t_out[" + std::to_string(k) + "] = " +
                          std::to_string(t_out[k]) + ")");
  if (!t_out.allFinite()) throw ArgumentError(f + ": output times must be finite");
  const bool adaptive = opt.method == SimulationOptions::Method::CvodeBdf || opt.method == SimulationOptions::Method::IdaBdf;
  if (!adaptive && !(opt.step > 0))
    throw ArgumentError(f + ": the fixed step must be > 0, got " + std::to_string(opt.step));
  if (!(opt.rtol > 0) || !(opt.atol > 0)) throw ArgumentError(f + ": rtol and atol must be > 0");
}

void integrate(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
               const OutputFn& out, std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  if (opt.method == SimulationOptions::Method::IdaBdf && ode.has_projection())
    throw ArgumentError("IDA cannot project this system back onto its invariants (unit quaternions, closed loops); "
                        "use cvode or rk4");
  const auto t0 = std::chrono::steady_clock::now();
  if (opt.method == SimulationOptions::Method::CvodeBdf) integrate_cvode(ode, y0, t_out, opt, out, events, stats);
  else if (opt.method == SimulationOptions::Method::IdaBdf) integrate_ida(ode, y0, t_out, opt, out, events, stats);
  else integrate_fixed_step(ode, y0, t_out, opt, out, events, stats);
  stats.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

class CompliantArmOde : public Ode {
 public:
  CompliantArmOde(const SmallDeformationModel& sm, Controller* ctrl, const Trajectory* motion)
      : sm_(sm), ctrl_(ctrl), motion_(motion), d_(sm), dd_(sm), n_(sm.n()), gaps_(sm) {
    const int nx = sm.nx();
    x_.resize(nx);
    xd_.resize(nx);
    u_ = Eigen::VectorXd::Zero(n_);
    in_ = Eigen::VectorXd::Zero(n_);
    for (int i = 0; i < n_; ++i)
      for (int c = 0; c < 7; ++c) {
        positions.push_back(14 * i + c);
        rates.push_back(14 * i + 7 + c);
      }
    // block band: a joint's accelerations depend on its parent's, its children's and its
    // siblings' blocks; rows of block i (rates at 7..13), columns of block j (0..13)
    int below = 0, above = 0;
    for (int i = 1; i <= n_; ++i)
      for (int j = 1; j <= n_; ++j) {
        const bool related = j == i || sm.joints[i].parent == j || sm.joints[j].parent == i ||
                             (sm.joints[j].parent == sm.joints[i].parent && j != i);
        if (!related) continue;
        if (j <= i) below = std::max(below, i - j);
        if (j >= i) above = std::max(above, j - i);
      }
    newton_block_size = 7;
    newton_block_lower = below;
    newton_block_upper = above;
    ml_ = 14 * below + 13;
    mu_ = std::max(14 * above + 6, 7);
  }

  int size() const override { return 14 * n_; }
  int lower_bandwidth() const override { return std::min(ml_, size() - 1); }
  int upper_bandwidth() const override { return std::min(mu_, size() - 1); }

  void split(const Eigen::VectorXd& y) {
    for (int i = 0; i < n_; ++i) {
      x_.segment<7>(7 * i) = y.segment<7>(14 * i);
      xd_.segment<7>(7 * i) = y.segment<7>(14 * i + 7);
    }
  }

  /// The motor inputs and state acceleration at (t, y); for the prescribed problem u from inverse dynamics.
  const Eigen::VectorXd& evaluate(double t, const Eigen::VectorXd& y) {
    split(y);
    if (motion_) {
      Eigen::VectorXd q, qd;
      motion_->evaluate(t, q, qd, in_);
      u_ = small_deformation_inverse_dynamics<double>(sm_, d_, x_, xd_, in_);
    } else {
      ctrl_->compute(t, x_, xd_, u_);
      if (u_.size() != n_ || !u_.allFinite())
        throw SimulationError("the controller returned " + std::to_string(u_.size()) + " inputs" +
                              (u_.allFinite() ? "" : " with non-finite entries") + " at t = " + std::to_string(t) +
                              " s (expected " + std::to_string(n_) + " finite values)");
      small_deformation_forward_dynamics<double>(sm_, d_, x_, xd_, u_);
    }
    return d_.xdd;
  }

  /// The motor inputs at (t, y) (and the state split), without the forward dynamics when a
  /// controller gives them.
  void inputs(double t, const Eigen::VectorXd& y) {
    if (motion_) {
      evaluate(t, y);
      return;
    }
    split(y);
    ctrl_->compute(t, x_, xd_, u_);
  }

  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& f) override {
    const Eigen::VectorXd& xdd = evaluate(t, y);
    f.resize(size());
    for (int i = 0; i < n_; ++i) {
      f.segment<7>(14 * i) = xd_.segment<7>(7 * i);
      f.segment<7>(14 * i + 7) = xdd.segment<7>(7 * i);
    }
    if (!f.allFinite()) {
      int joint = 1;
      for (int i = 0; i < n_; ++i)
        if (!f.segment<14>(14 * i).allFinite()) { joint = i + 1; break; }
      throw SimulationError("the dynamics are not finite at " + state_summary(t, y) + ", joint '" +
                            sm_.compliant.rigid.names[joint] + "'");
    }
  }

  void band_jacobian(double t, const Eigen::VectorXd& y, const std::function<void(int, int, double)>& put) override {
    evaluate(t, y);  // u at y (held fixed when the controller is not differentiable)
    const Eigen::VectorXd u_fixed = u_, in_fixed = in_;
    const int N = size(), ml = lower_bandwidth(), mu = upper_bandwidth(), w = ml + mu + 1;
    VectorX<Dual> x(sm_.nx()), xd(sm_.nx()), u;
    for (int g = 0; g < std::min(w, N); ++g) {
      for (int i = 0; i < n_; ++i)
        for (int c = 0; c < 7; ++c) {
          const int jx = 14 * i + c, jv = jx + 7;
          x[7 * i + c] = Dual(y[jx], jx % w == g ? 1.0 : 0.0);
          xd[7 * i + c] = Dual(y[jv], jv % w == g ? 1.0 : 0.0);
        }
      const VectorX<Dual>* xdd;
      if (motion_) {
        const VectorX<Dual> qdd = in_fixed.cast<Dual>();
        small_deformation_dynamics<Dual>(sm_, dd_, x, xd, qdd, SmallDeformationProblem::Inverse);
        xdd = &dd_.xdd;
      } else {
        if (ctrl_->differentiable()) ctrl_->compute(t, x, xd, u);
        else u = u_fixed.cast<Dual>();
        small_deformation_dynamics<Dual>(sm_, dd_, x, xd, u, SmallDeformationProblem::Forward);
        xdd = &dd_.xdd;
      }
      for (int col = g; col < N; col += w)
        for (int row = std::max(0, col - mu); row <= std::min(N - 1, col + ml); ++row) {
          const int i = row / 14, c = row % 14;
          const double v = c < 7 ? xd[7 * i + c].deriv() : (*xdd)[7 * i + c - 7].deriv();
          if (v != 0.0) put(row, col, v);
        }
    }
  }

  int num_events() const override { return gaps_.size(); }
  void events(double, const Eigen::VectorXd& y, double* g) override {
    gaps_.evaluate([&y](int i) { return y[14 * (i - 1) + 6]; }, g);
  }
  int event_joint(int k) const { return gaps_.joint(k); }
  const Eigen::VectorXd& x() const { return x_; }
  const Eigen::VectorXd& xd() const { return xd_; }
  const Eigen::VectorXd& u() const { return u_; }

 private:
  const SmallDeformationModel& sm_;
  Controller* ctrl_;
  const Trajectory* motion_;
  SmallDeformationData d_;
  SmallDeformationDataTpl<Dual> dd_;
  int n_, ml_ = 0, mu_ = 0;
  Eigen::VectorXd x_, xd_, u_, in_;
  BacklashGaps gaps_;
};

SimulationResult run(const SmallDeformationModel& sm, CompliantArmOde& ode, const Eigen::VectorXd& x0,
                     const Eigen::VectorXd& xd0, const Eigen::VectorXd& t_out, const SimulationOptions& opt) {
  const char* fn = "simulate";
  check_size<double>(x0, sm.nx(), "x0", fn);
  check_size<double>(xd0, sm.nx(), "xd0", fn);
  check_request(t_out, opt, fn);
  const int n = sm.n();
  Eigen::VectorXd y0(14 * n);
  for (int i = 0; i < n; ++i) {
    y0.segment<7>(14 * i) = x0.segment<7>(7 * i);
    y0.segment<7>(14 * i + 7) = xd0.segment<7>(7 * i);
  }
  SimulationResult res;
  const Eigen::Index K = t_out.size();
  res.t = t_out;
  res.x.resize(K, sm.nx());
  res.xd.resize(K, sm.nx());
  res.u.resize(K, n);
  auto out = [&](int k, double t, const Eigen::VectorXd& y) {
    ode.inputs(t, y);
    res.x.row(k) = ode.x().transpose();
    res.xd.row(k) = ode.xd().transpose();
    res.u.row(k) = ode.u().transpose();
  };
  std::vector<std::pair<double, int>> ev;
  integrate(ode, y0, t_out, opt, out, ev, res.stats);
  for (const auto& e : ev)
    res.events.push_back({e.first, ode.event_joint(std::abs(e.second) - 1), e.second > 0});
  return res;
}

}  // namespace
}  // namespace detail

SimulationResult simulate(const SmallDeformationModel& sm, const Eigen::VectorXd& x0, const Eigen::VectorXd& xd0,
                          const Eigen::VectorXd& t_out, Controller& controller, const SimulationOptions& options) {
  detail::CompliantArmOde ode(sm, &controller, nullptr);
  return detail::run(sm, ode, x0, xd0, t_out, options);
}

SimulationResult simulate_prescribed(const SmallDeformationModel& sm, const Trajectory& motion,
                                     const Eigen::VectorXd& x0, const Eigen::VectorXd& xd0,
                                     const Eigen::VectorXd& t_out, const SimulationOptions& options) {
  if (motion.size() != sm.n())
    throw ArgumentError("simulate_prescribed: the trajectory has " + std::to_string(motion.size()) +
                        " joints, the model " + std::to_string(sm.n()));
  for (int i = 1; i <= sm.n(); ++i)
    if (sm.joints[i].drive == DriveType::Passive)
      throw ModelError("simulate_prescribed: joint '" + sm.compliant.rigid.names[i] +
                       "' is passive; its motion cannot be prescribed");
  Eigen::VectorXd x = x0, xd = xd0;
  detail::check_size<double>(x, sm.nx(), "x0", "simulate_prescribed");
  detail::check_size<double>(xd, sm.nx(), "xd0", "simulate_prescribed");
  if (t_out.size() < 1) throw ArgumentError("simulate_prescribed: no output times");
  const TrajectoryPoint p = motion(t_out[0]);
  for (int i = 0; i < sm.n(); ++i) {
    x[7 * i] = p.q[i];
    xd[7 * i] = p.qd[i];
  }
  detail::CompliantArmOde ode(sm, nullptr, &motion);
  return detail::run(sm, ode, x, xd, t_out, options);
}

}  // namespace flexdyn
