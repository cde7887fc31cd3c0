// simulate() of the exact compliant model (compliant/model.hpp): the augmented tree as a
// first-order system y = (q, v), y' = (configuration_rate(q, v), compliant_forward_dynamics(q, v, u)).
//   CVODE BDF   dense Newton systems; the Jacobian by forward-mode autodiff, one sweep per state
//               entry (the articulated-body accelerations couple every joint), differentiable
//               controllers differentiated; quaternions projected back to unit norm after every step.
//   RK4         fixed step, quaternions normalised after every step.
// Newmark-beta and IDA need a second-order system without projection; they raise ArgumentError.
// Events: backlash contact and separation of every revolute gear joint with a clearance; delta_z
// is the axial component of the exact rotational deformation log(R_X R_a(theta / N)^T).
#include <cmath>

#include "flexdyn/compliant/dynamics.hpp"
#include "flexdyn/model/configuration.hpp"
#include "flexdyn/spatial/so3.hpp"
#include "flexdyn/simulation/simulate.hpp"
#include "integrators/ode.hpp"
#include "tool_levers.hpp"

namespace flexdyn {
namespace detail {
namespace {

class CompliantOde : public ModelOde {
 public:
  CompliantOde(const CompliantModel& cm, Controller* ctrl)
      : cm_(cm), ctrl_(ctrl), cd_(cm_), aug_(cm_.augmented.cast<Dual>()), ad_(aug_), nq_(cm_.nq()), nv_(cm_.nv()) {
    for (int i = 1; i < cm.rigid.njoints; ++i)
      if (cm.compliant[i] && cm.rotor_joint[i] >= 0 && cm.params[i].backlash > 0 &&
          cm.rigid.joints[i].type != JointType::Prismatic)
        gaps_.add(i, cm.rigid.names[i], cm.params[i].backlash);
  }

  int size() const override { return nq_ + nv_; }
  int nq() const override { return nq_; }
  int nv() const override { return nv_; }
  int nu() const override { return cm_.nu(); }
  int lower_bandwidth() const override { return size() - 1; }
  int upper_bandwidth() const override { return size() - 1; }
  bool has_projection() const override { return true; }
  bool projection_optional() const override { return true; }
  void project(double, Eigen::VectorXd& y) override { normalize(cm_.augmented, y.head(nq_)); }

  /// The controller's inputs at (t, y).
  void inputs(double t, const Eigen::VectorXd& y) override {
    q_ = y.head(nq_);
    v_ = y.tail(nv_);
    controller_inputs(ctrl_, t, q_, v_, cm_.nu(), u_);
  }

  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& f) override {
    inputs(t, y);
    const Eigen::VectorXd& a = compliant_forward_dynamics(cm_, cd_, q_, v_, u_);
    f.resize(size());
    f.head(nq_) = configuration_rate<double>(cm_.augmented, q_, v_);
    f.tail(nv_) = a;
    if (!f.allFinite()) throw SimulationError("the exact dynamics are not finite at " + state_summary(t, y));
  }

  /// Dense df/dy, one forward-mode sweep per column.
  void band_jacobian(double t, const Eigen::VectorXd& y, const std::function<void(int, int, double)>& put) override {
    inputs(t, y);
    const Eigen::VectorXd u_fixed = u_;
    VectorX<Dual> q(nq_), v(nv_), tau, u;
    for (int col = 0; col < size(); ++col) {
      for (int k = 0; k < nq_; ++k) q[k] = Dual(y[k], k == col ? 1.0 : 0.0);
      for (int k = 0; k < nv_; ++k) v[k] = Dual(y[nq_ + k], nq_ + k == col ? 1.0 : 0.0);
      controller_inputs(ctrl_, t, q, v, u_fixed, u);
      const VectorX<Dual> qd = configuration_rate<Dual>(aug_, q, v);
      const VectorX<Dual>& a = compliant_forward_dynamics<Dual>(cm_, aug_, ad_, tau, q, v, u);
      for (int row = 0; row < nq_; ++row)
        if (qd[row].deriv() != 0.0) put(row, col, qd[row].deriv());
      for (int row = 0; row < nv_; ++row)
        if (a[row].deriv() != 0.0) put(nq_ + row, col, a[row].deriv());
    }
  }

  /// The tool's lever arms: per configuration entry (quaternions kept unit), and per velocity
  /// entry through q (+) v (the configuration's own integration, quaternions included).
  bool tool_levers(const Eigen::VectorXd& y0, const std::string& frame, Eigen::VectorXd& lq,
                   Eigen::VectorXd& lv) override {
    const std::string f = tool_frame_of(cm_, frame);
    const Eigen::VectorXd q0 = y0.head(nq_);
    // a quaternion entry is perturbed on the unit sphere (normalised): its radial part moves nothing
    lq = position_levers(
        [&](const Eigen::VectorXd& q) {
          Eigen::VectorXd unit = q;
          normalize(cm_.augmented, unit);
          return tool_position(cm_, unit, f);
        },
        q0);
    lv = position_levers(
        [&](const Eigen::VectorXd& dv) { return tool_position(cm_, flexdyn::integrate(cm_.augmented, q0, dv), f); },
        Eigen::VectorXd::Zero(nv_));
    return true;
  }

  int num_events() const override { return gaps_.size(); }
  void events(double, const Eigen::VectorXd& y, double* g) override {
    gaps_.evaluate([&](int k) { return axial_deformation(y, gaps_.gap(k).joint); }, g);
  }
  SimulationEvent event(double t, int k, bool rising) const override { return gaps_.event(t, k, rising); }

 private:
  /// a . log(R_X R_a(theta / N)^T) of gear joint i.
  double axial_deformation(const Eigen::VectorXd& y, int i) const {
    const auto& jl = cm_.augmented.joints[cm_.link_joint[i]];
    const auto& jr = cm_.augmented.joints[cm_.rotor_joint[i]];
    const Eigen::Vector3d a = cm_.rigid.joints[i].axis;
    const double qm = y[jr.idx_q] / cm_.params[i].gear_ratio;
    const Eigen::Quaterniond quat(y[jl.idx_q + 6], y[jl.idx_q + 3], y[jl.idx_q + 4], y[jl.idx_q + 5]);
    const Eigen::Matrix3d R_J = axis_rotation<double>(a, std::cos(qm), std::sin(qm));
    return a.dot(so3_log<double>(Eigen::Matrix3d(quat.normalized().toRotationMatrix() * R_J.transpose())));
  }

  const CompliantModel& cm_;
  Controller* ctrl_;
  CompliantData cd_;
  ModelTpl<Dual> aug_;
  DataTpl<Dual> ad_;
  int nq_, nv_;
  BacklashGaps gaps_;
};

}  // namespace
}  // namespace detail

SimulationResult simulate(const CompliantModel& cm, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                          const Eigen::VectorXd& t_out, Controller* controller, const SimulationOptions& options) {
  const char* fn = "simulate";
  detail::check_controller(controller, &cm, "CompliantModel", fn);
  detail::check_size<double>(q0, cm.nq(), "q0", fn);
  detail::check_size<double>(v0, cm.nv(), "v0", fn);
  check_configuration(cm.augmented, q0, fn);
  if (!v0.allFinite()) throw ArgumentError(std::string(fn) + ": v0 has non-finite entries");
  detail::CompliantOde ode(cm, controller);
  Eigen::VectorXd y0(ode.size());
  y0 << q0, v0;
  return detail::run_simulation(ode, y0, t_out, options, fn);
}

}  // namespace flexdyn
