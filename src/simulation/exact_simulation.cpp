// simulate_exact(): the exact compliant arm (augmented tree) as a first-order system
// y = (q, v), y' = (configuration_rate(q, v), compliant_forward_dynamics(q, v, u)).
#include "flexdyn/simulation/exact_simulation.hpp"

#include <cstdlib>

#include "flexdyn/compliant/dynamics.hpp"
#include "flexdyn/model/configuration.hpp"
#include "integrators/ode.hpp"

namespace flexdyn {
namespace detail {
namespace {

class ExactArmOde : public Ode {
 public:
  ExactArmOde(const SmallDeformationModel& sm, Controller& ctrl)
      : sm_(sm), cm_(sm.compliant), ctrl_(ctrl), cd_(cm_), aug_(cm_.augmented.cast<Dual>()), ad_(aug_),
        nq_(cm_.nq()), nv_(cm_.nv()), gaps_(sm) {}

  int size() const override { return nq_ + nv_; }
  int lower_bandwidth() const override { return size() - 1; }
  int upper_bandwidth() const override { return size() - 1; }
  bool has_projection() const override { return true; }
  void project(double, Eigen::VectorXd& y) override { normalize(cm_.augmented, y.head(nq_)); }

  /// The controller's inputs at (t, y), from the small-deformation view of the state.
  void inputs(double t, const Eigen::VectorXd& y) {
    q_ = y.head(nq_);
    v_ = y.tail(nv_);
    exact_to_small_state(sm_, q_, v_, x_, xd_);
    ctrl_.compute(t, x_, xd_, u_);
    if (u_.size() != cm_.nu() || !u_.allFinite())
      throw SimulationError("the controller returned " + std::to_string(u_.size()) + " inputs" +
                            (u_.allFinite() ? "" : " with non-finite entries") + " at t = " + std::to_string(t) +
                            " s (expected " + std::to_string(cm_.nu()) + " finite values)");
  }

  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& f) override {
    inputs(t, y);
    const Eigen::VectorXd& a = compliant_forward_dynamics(cm_, cd_, q_, v_, u_);
    f.resize(size());
    f.head(nq_) = configuration_rate<double>(cm_.augmented, q_, v_);
    f.tail(nv_) = a;
    if (!f.allFinite()) throw SimulationError("the exact dynamics are not finite at " + state_summary(t, y));
  }

  /// Dense df/dy, one forward-mode sweep per column; the motor inputs held at their value at y.
  void band_jacobian(double t, const Eigen::VectorXd& y, const std::function<void(int, int, double)>& put) override {
    inputs(t, y);
    const VectorX<Dual> u = u_.cast<Dual>();
    VectorX<Dual> q(nq_), v(nv_), tau;
    for (int col = 0; col < size(); ++col) {
      for (int k = 0; k < nq_; ++k) q[k] = Dual(y[k], k == col ? 1.0 : 0.0);
      for (int k = 0; k < nv_; ++k) v[k] = Dual(y[nq_ + k], nq_ + k == col ? 1.0 : 0.0);
      const VectorX<Dual> qd = configuration_rate<Dual>(aug_, q, v);
      const VectorX<Dual>& a = compliant_forward_dynamics<Dual>(cm_, aug_, ad_, tau, q, v, u);
      for (int row = 0; row < nq_; ++row)
        if (qd[row].deriv() != 0.0) put(row, col, qd[row].deriv());
      for (int row = 0; row < nv_; ++row)
        if (a[row].deriv() != 0.0) put(nq_ + row, col, a[row].deriv());
    }
  }

  /// Backlash contact (delta_z^2 = b^2) of every gear joint with a clearance; delta_z is the
  /// axial component of the exact rotational deformation log R_D.
  int num_events() const override { return gaps_.size(); }
  void events(double, const Eigen::VectorXd& y, double* g) override {
    exact_to_small_state(sm_, y.head(nq_), y.tail(nv_), ex_, exd_);
    gaps_.evaluate([this](int i) { return ex_[7 * (i - 1) + 6]; }, g);
  }
  int event_joint(int k) const { return gaps_.joint(k); }

  const Eigen::VectorXd& u() const { return u_; }

 private:
  const SmallDeformationModel& sm_;
  const CompliantModel& cm_;
  Controller& ctrl_;
  CompliantData cd_;
  ModelTpl<Dual> aug_;
  DataTpl<Dual> ad_;
  int nq_, nv_;
  Eigen::VectorXd q_, v_, x_, xd_, u_, ex_, exd_;
  BacklashGaps gaps_;
};

}  // namespace
}  // namespace detail

ExactSimulationResult simulate_exact(const SmallDeformationModel& sm, const Eigen::VectorXd& q0,
                                     const Eigen::VectorXd& v0, const Eigen::VectorXd& t_out, Controller& controller,
                                     const SimulationOptions& options) {
  const char* fn = "simulate_exact";
  const CompliantModel& cm = sm.compliant;
  detail::check_size<double>(q0, cm.nq(), "q0", fn);
  detail::check_size<double>(v0, cm.nv(), "v0", fn);
  check_configuration(cm.augmented, q0, fn);
  if (!v0.allFinite()) throw ArgumentError(std::string(fn) + ": v0 has non-finite entries");
  detail::check_request(t_out, options, fn);
  detail::ExactArmOde ode(sm, controller);
  Eigen::VectorXd y0(ode.size());
  y0 << q0, v0;
  ExactSimulationResult res;
  const Eigen::Index K = t_out.size();
  res.t = t_out;
  res.q.resize(K, cm.nq());
  res.v.resize(K, cm.nv());
  res.u.resize(K, cm.nu());
  auto out = [&](int k, double t, const Eigen::VectorXd& y) {
    ode.inputs(t, y);
    res.q.row(k) = y.head(cm.nq()).transpose();
    res.v.row(k) = y.tail(cm.nv()).transpose();
    res.u.row(k) = ode.u().transpose();
  };
  std::vector<std::pair<double, int>> events;
  detail::integrate(ode, y0, t_out, options, out, events, res.stats);
  for (const auto& e : events) res.events.push_back({e.first, ode.event_joint(std::abs(e.second) - 1), e.second > 0});
  return res;
}

}  // namespace flexdyn
