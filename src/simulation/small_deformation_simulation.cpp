// simulate() and simulate_prescribed() of the small-deformation model: the arm as a
// first-order system with interleaved per-joint blocks [x_i (7), xd_i (7)], so
// that its Jacobian is block-banded (a joint's accelerations depend on its own
// spring, its parent's, its children's and its siblings').
#include <algorithm>
#include <cmath>

#include "flexdyn/simulation/simulate.hpp"
#include "flexdyn/small_deformation/dynamics.hpp"
#include "flexdyn/small_deformation/state_conversion.hpp"
#include "integrators/ode.hpp"
#include "tool_levers.hpp"

namespace flexdyn {
namespace detail {

namespace {

class SmallDeformationOde : public ModelOde {
 public:
  SmallDeformationOde(const SmallDeformationModel& sm, Controller* ctrl, const Trajectory* motion)
      : sm_(sm), ctrl_(ctrl), motion_(motion), d_(sm), dd_(sm), n_(sm.n()) {
    for (int i = 1; i <= sm.n(); ++i)
      if (sm.joints[i].drive == DriveType::Gear && sm.joints[i].params.backlash > 0)
        gaps_.add(i, sm.compliant.rigid.names[i], sm.joints[i].params.backlash);
    const int nx = sm.nx();
    q_.resize(nx);
    v_.resize(nx);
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
  int nq() const override { return sm_.nx(); }
  int nv() const override { return sm_.nx(); }
  int nu() const override { return n_; }
  int lower_bandwidth() const override { return std::min(ml_, size() - 1); }
  int upper_bandwidth() const override { return std::min(mu_, size() - 1); }

  void split(const Eigen::VectorXd& y) {
    for (int i = 0; i < n_; ++i) {
      q_.segment<7>(7 * i) = y.segment<7>(14 * i);
      v_.segment<7>(7 * i) = y.segment<7>(14 * i + 7);
    }
  }

  /// The motor inputs and state acceleration at (t, y); for the prescribed problem u from inverse dynamics.
  const Eigen::VectorXd& evaluate(double t, const Eigen::VectorXd& y) {
    split(y);
    if (motion_) {
      Eigen::VectorXd q, qd;
      motion_->evaluate(t, q, qd, in_);
      u_ = small_deformation_inverse_dynamics<double>(sm_, d_, q_, v_, in_);
    } else {
      controller_inputs(ctrl_, t, q_, v_, n_, u_);
      small_deformation_forward_dynamics<double>(sm_, d_, q_, v_, u_);
    }
    return d_.xdd;
  }

  /// The motor inputs at (t, y) (and the state split), without the forward dynamics when a
  /// controller gives them.
  void inputs(double t, const Eigen::VectorXd& y) override {
    if (motion_) {
      evaluate(t, y);
      return;
    }
    split(y);
    controller_inputs(ctrl_, t, q_, v_, n_, u_);
  }

  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& f) override {
    const Eigen::VectorXd& xdd = evaluate(t, y);
    f.resize(size());
    for (int i = 0; i < n_; ++i) {
      f.segment<7>(14 * i) = v_.segment<7>(7 * i);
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
        controller_inputs(ctrl_, t, x, xd, u_fixed, u);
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

  Eigen::VectorXd map_tolerances(const Eigen::VectorXd& tq, const Eigen::VectorXd& tv) const override {
    Eigen::VectorXd a(size());
    for (int i = 0; i < n_; ++i) {
      a.segment<7>(14 * i) = tq.segment<7>(7 * i);
      a.segment<7>(14 * i + 7) = tv.segment<7>(7 * i);
    }
    return a;
  }

  /// The tool's lever arms on the exact kinematics of the deformed arm (the rate of an entry
  /// moves the tool through its entry).
  bool tool_levers(const Eigen::VectorXd& y0, const std::string& frame, Eigen::VectorXd& lq,
                   Eigen::VectorXd& lv) override {
    split(y0);
    const std::string f = tool_frame_of(sm_.compliant, frame);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(sm_.nx());
    Eigen::VectorXd q, v;
    lq = position_levers(
        [&](const Eigen::VectorXd& x) {
          small_to_exact_state(sm_, x, zero, q, v);
          return tool_position(sm_.compliant, q, f);
        },
        q_);
    lv = lq;
    return true;
  }

  int num_events() const override { return gaps_.size(); }
  void events(double, const Eigen::VectorXd& y, double* g) override {
    gaps_.evaluate([&](int k) { return y[14 * (gaps_.gap(k).joint - 1) + 6]; }, g);
  }
  SimulationEvent event(double t, int k, bool rising) const override { return gaps_.event(t, k, rising); }


 private:
  const SmallDeformationModel& sm_;
  Controller* ctrl_;
  const Trajectory* motion_;
  SmallDeformationData d_;
  SmallDeformationDataTpl<Dual> dd_;
  int n_, ml_ = 0, mu_ = 0;
  Eigen::VectorXd in_;
  BacklashGaps gaps_;
};


/// y0: interleaved per-joint blocks [x_i (7), xd_i (7)].
Eigen::VectorXd interleave(const SmallDeformationModel& sm, const Eigen::VectorXd& x0, const Eigen::VectorXd& xd0,
                           const char* fn) {
  check_size<double>(x0, sm.nx(), "x0", fn);
  check_size<double>(xd0, sm.nx(), "xd0", fn);
  Eigen::VectorXd y0(14 * sm.n());
  for (int i = 0; i < sm.n(); ++i) {
    y0.segment<7>(14 * i) = x0.segment<7>(7 * i);
    y0.segment<7>(14 * i + 7) = xd0.segment<7>(7 * i);
  }
  return y0;
}

}  // namespace
}  // namespace detail

SimulationResult simulate(const SmallDeformationModel& sm, const Eigen::VectorXd& x0, const Eigen::VectorXd& xd0,
                          const Eigen::VectorXd& t_out, Controller* controller, const SimulationOptions& options) {
  detail::check_controller(controller, &sm, "SmallDeformationModel", "simulate");
  detail::SmallDeformationOde ode(sm, controller, nullptr);
  return detail::run_simulation(ode, detail::interleave(sm, x0, xd0, "simulate"), t_out, options, "simulate");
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
  detail::SmallDeformationOde ode(sm, nullptr, &motion);
  return detail::run_simulation(ode, detail::interleave(sm, x, xd, "simulate_prescribed"), t_out, options,
                                "simulate_prescribed");
}

}  // namespace flexdyn
