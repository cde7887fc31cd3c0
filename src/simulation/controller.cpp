// Controllers (simulation/controller.hpp).
#include "flexdyn/simulation/controller.hpp"

#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/rnea.hpp"

#include <cmath>

namespace flexdyn {

void Controller::compute(double, const VectorX<Dual>&, const VectorX<Dual>&, VectorX<Dual>&) {
  throw Error("this controller has no differentiable version");
}

Eigen::VectorXd motor_angles(const SmallDeformationModel& sm, const Eigen::VectorXd& x) {
  Eigen::VectorXd q(sm.n());
  for (int i = 0; i < sm.n(); ++i) q[i] = x[7 * i];
  return q;
}

namespace {

/// The rigid model's configuration at motor-side angles q (continuous joints: cos, sin).
Eigen::VectorXd rigid_q(const Model& rm, const Eigen::VectorXd& q) {
  Eigen::VectorXd r(rm.nq);
  for (int i = 1; i < rm.njoints; ++i) {
    const auto& j = rm.joints[i];
    if (j.type == JointType::RevoluteUnbounded) {
      r[j.idx_q] = std::cos(q[i - 1]);
      r[j.idx_q + 1] = std::sin(q[i - 1]);
    } else {
      r[j.idx_q] = q[i - 1];
    }
  }
  return r;
}

void check_trajectory(const SmallDeformationModel& sm, const std::shared_ptr<const Trajectory>& t, const char* who) {
  if (!t) throw ArgumentError(std::string(who) + ": no desired trajectory");
  if (t->size() != sm.n())
    throw ArgumentError(std::string(who) + ": the trajectory has " + std::to_string(t->size()) +
                        " joints, the model " + std::to_string(sm.n()));
}

}  // namespace

PDController::PDController(const SmallDeformationModel& sm, std::shared_ptr<const Trajectory> desired,
                           bool gravity_compensation, bool velocity_feedforward)
    : sm_(sm), desired_(std::move(desired)), gravity_(gravity_compensation), velocity_ff_(velocity_feedforward),
      rigid_data_(sm.compliant.rigid) {
  check_trajectory(sm, desired_, "PDController");
  const int n = sm.n();
  kp.resize(n);
  kv.resize(n);
  km.resize(n);
  scale.resize(n);
  for (int i = 1; i <= n; ++i) {
    const CompliantJointParams& p = sm.joints[i].params;
    kp[i - 1] = p.kp;
    kv[i - 1] = p.kv;
    km[i - 1] = p.motor_constant;
    scale[i - 1] = p.drive == DriveType::Gear ? p.gear_ratio : 1.0;
  }
}

template <typename S>
void PDController::law(double t, const VectorX<S>& x, const VectorX<S>& xd, VectorX<S>& u) {
  const int n = sm_.n();
  if (!(t == cached_t_)) {
    desired_->evaluate(t, cached_.q, cached_.qd, cached_.qdd);
    cached_gravity_ = Eigen::VectorXd::Zero(n);
    if (gravity_) {
      const Model& rm = sm_.compliant.rigid;
      const Eigen::VectorXd& g = generalized_gravity(rm, rigid_data_, rigid_q(rm, cached_.q));
      for (int i = 0; i < n; ++i) cached_gravity_[i] = g[rm.joints[i + 1].idx_v] / scale[i];
    }
    cached_t_ = t;
  }
  const TrajectoryPoint& d = cached_;
  u.resize(n);
  for (int i = 0; i < n; ++i)
    u[i] = S(km[i]) * (S(kp[i] * scale[i]) * (S(d.q[i]) - x[7 * i]) +
                       S(kv[i] * scale[i]) * (S(velocity_ff_ ? d.qd[i] : 0.0) - xd[7 * i])) +
           S(cached_gravity_[i]);
}

void PDController::compute(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& xd, Eigen::VectorXd& u) {
  law<double>(t, x, xd, u);
}
void PDController::compute(double t, const VectorX<Dual>& x, const VectorX<Dual>& xd, VectorX<Dual>& u) {
  law<Dual>(t, x, xd, u);
}

ComputedTorqueController::ComputedTorqueController(const SmallDeformationModel& sm,
                                                   std::shared_ptr<const Trajectory> desired, double kp, double kv)
    : sm_(sm), desired_(std::move(desired)), kp_(kp), kv_(kv), data_(sm.compliant.rigid) {
  check_trajectory(sm, desired_, "ComputedTorqueController");
  rotor_ = Eigen::VectorXd::Zero(sm.n());
  for (int i = 1; i <= sm.n(); ++i)
    if (sm.joints[i].drive == DriveType::Gear)
      rotor_[i - 1] = sm.joints[i].gear_ratio * sm.joints[i].gear_ratio * sm.joints[i].rotor_Ia;
}

void ComputedTorqueController::compute(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& xd,
                                       Eigen::VectorXd& u) {
  const TrajectoryPoint d = (*desired_)(t);
  const int n = sm_.n();
  Eigen::VectorXd q(n), qd(n);
  for (int i = 0; i < n; ++i) {
    q[i] = x[7 * i];
    qd[i] = xd[7 * i];
  }
  const Eigen::VectorXd a = d.qdd + kv_ * (d.qd - qd) + kp_ * (d.q - q);
  const Model& rm = sm_.compliant.rigid;
  const Eigen::VectorXd tau = rnea(rm, data_, rigid_q(rm, q), qd, a);
  u.resize(n);
  for (int i = 0; i < n; ++i) {
    const double s = sm_.joints[i + 1].drive == DriveType::Gear ? sm_.joints[i + 1].gear_ratio : 1.0;
    u[i] = (tau[rm.joints[i + 1].idx_v] + rotor_[i] * a[i]) / s;
  }
}

}  // namespace flexdyn
