// Motor maps and controllers (simulation/controller.hpp).
#include "flexdyn/simulation/controller.hpp"

#include <cmath>
#include <type_traits>

#include "flexdyn/algorithm/rnea.hpp"
#include "flexdyn/compliant/joint_twist.hpp"
#include "flexdyn/contact/contact_model.hpp"

namespace flexdyn {

void Controller::compute(double, const VectorX<Dual>&, const VectorX<Dual>&, VectorX<Dual>&) {
  throw Error("this controller has no differentiable version");
}

namespace {

bool one_dof(JointType t) { return t != JointType::FreeFlyer && t != JointType::Planar; }

/// The gains, ratio and rotor of a compliant joint's motor.
void set_drive(MotorCoordinate& mc, const CompliantJointParams& p, const Eigen::Vector3d& axis) {
  mc.kp = p.kp;
  mc.kv = p.kv;
  mc.km = p.motor_constant;
  if (p.drive == DriveType::Gear) {
    mc.ratio = p.gear_ratio;
    mc.reflected_inertia = p.gear_ratio * p.gear_ratio * axis.dot(p.rotor_inertia * axis);
  }
}

}  // namespace

MotorMap motor_map(const CompliantModel& cm) {
  MotorMap map;
  map.nu = cm.nu();
  map.rigid = &cm.rigid;
  map.model = &cm;
  map.model_kind = "CompliantModel";
  const Model& aug = cm.augmented;
  for (int i = 1; i < cm.rigid.njoints; ++i) {
    const auto& jr = cm.rigid.joints[i];
    if (!one_dof(jr.type)) continue;  // a floating base is not driven
    MotorCoordinate mc;
    mc.input = jr.idx_v;
    mc.joint = cm.rigid.names[i];
    mc.rigid_joint = i;
    mc.axis = jr.axis;
    const auto& jl = aug.joints[cm.link_joint[i]];
    if (!cm.compliant[i]) {
      mc.kind = jr.type == JointType::RevoluteUnbounded ? MotorCoordinate::Kind::CosSin : MotorCoordinate::Kind::Scaled;
      mc.iq = jl.idx_q;
      mc.iv = jl.idx_v;
      mc.kp = cm.params[i].kp;
      mc.kv = cm.params[i].kv;
      mc.km = cm.params[i].motor_constant;
    } else {
      set_drive(mc, cm.params[i], jr.axis);
      if (cm.rotor_joint[i] >= 0) {  // the rotor angle over N
        const auto& jrot = aug.joints[cm.rotor_joint[i]];
        mc.iq = jrot.idx_q;
        mc.iv = jrot.idx_v;
        mc.scale = 1.0 / cm.params[i].gear_ratio;
      } else {  // direct drive and passive: the link's free twist
        mc.kind = MotorCoordinate::Kind::Twist;
        mc.iq = jl.idx_q;
        mc.iv = jl.idx_v;
      }
    }
    map.motors.push_back(mc);
  }
  return map;
}

MotorMap motor_map(const SmallDeformationModel& sm) {
  MotorMap map;
  map.nu = sm.n();
  map.rigid = &sm.compliant.rigid;
  map.model = &sm;
  map.model_kind = "SmallDeformationModel";
  for (int i = 1; i <= sm.n(); ++i) {
    const SmallDeformationJoint& J = sm.joints[static_cast<std::size_t>(i)];
    MotorCoordinate mc;
    mc.iq = mc.iv = 7 * (i - 1);  // x holds the motor-side angle
    mc.input = i - 1;
    mc.joint = sm.compliant.rigid.names[i];
    mc.rigid_joint = i;
    set_drive(mc, J.params, sm.compliant.rigid.joints[i].axis);
    if (J.drive == DriveType::Gear) mc.reflected_inertia = J.gear_ratio * J.gear_ratio * J.rotor_Ia;
    map.motors.push_back(mc);
  }
  return map;
}

MotorMap motor_map(const ClosedLinkModel& m) {
  MotorMap map;
  map.nu = m.ninputs;
  map.model = &m;
  map.model_kind = "ClosedLinkModel";
  std::vector<MotorCoordinate> by_input(static_cast<std::size_t>(m.ninputs));
  for (int j = 0; j < m.njoints(); ++j) {
    const int k = m.input[j];
    if (k < 0) continue;
    const ClosedLinkJoint& jt = m.joints[j];
    if (m.rotor[j] < 0)
      throw ModelError("PDController: joint '" + jt.name +
                       "' of the closed-link model is direct-drive; the PD law acts on rotor angles (use a "
                       "callback controller)");
    MotorCoordinate& mc = by_input[static_cast<std::size_t>(k)];
    mc.iq = 7 * m.nlinks() + m.rotor[j];
    mc.iv = 6 * m.nlinks() + m.rotor[j];
    mc.scale = 1.0 / jt.params.gear_ratio;
    mc.input = k;
    mc.joint = jt.name;
    set_drive(mc, jt.params, jt.axis);
    mc.km = 1.0;  // u is the command; the dynamics apply k_m u (seed 9.25)
  }
  map.motors = by_input;
  return map;
}

MotorMap motor_map(const RigidLoopModel& m) {
  MotorMap map;
  map.nu = m.nv();
  map.model = &m;
  map.model_kind = "RigidLoopModel";
  for (std::size_t k = 0; k < m.actuated.size(); ++k) {
    MotorCoordinate mc;
    mc.iq = mc.iv = mc.input = m.actuated[k];
    for (int j = 0; j < m.graph.njoints(); ++j)
      if (m.dof(j) == m.actuated[k]) {
        mc.joint = m.graph.joints[j].name;
        mc.kp = m.graph.joints[j].params.kp;
        mc.kv = m.graph.joints[j].params.kv;
      }
    map.motors.push_back(mc);  // u is the generalized force itself: s = 1, k_m = 1
  }
  return map;
}

MotorMap motor_map(const ContactModel& m) {
  MotorMap map = m.compliance ? motor_map(*m.compliance) : MotorMap();
  map.model = &m;
  map.model_kind = "ContactModel";
  if (m.compliance) return map;
  map.nu = m.nu();
  map.rigid = &m.robot;
  for (int i = 1; i < m.robot.njoints; ++i) {
    const auto& j = m.robot.joints[static_cast<std::size_t>(i)];
    if (!one_dof(j.type)) continue;  // a floating base is not driven
    MotorCoordinate mc;
    mc.kind = j.type == JointType::RevoluteUnbounded ? MotorCoordinate::Kind::CosSin : MotorCoordinate::Kind::Scaled;
    mc.iq = j.idx_q;
    mc.iv = mc.input = j.idx_v;
    mc.joint = m.robot.names[static_cast<std::size_t>(i)];
    mc.rigid_joint = i;
    mc.axis = j.axis;
    map.motors.push_back(mc);  // u is the generalized force itself: s = 1, k_m = 1, gains set by the user
  }
  return map;
}

template <typename S>
void motor_angles(const MotorMap& map, const VectorX<S>& q, const VectorX<S>& v, VectorX<S>& qm, VectorX<S>& qm_dot) {
  using std::atan2;
  qm.resize(map.size());
  qm_dot.resize(map.size());
  for (int k = 0; k < map.size(); ++k) {
    const MotorCoordinate& mc = map.motors[static_cast<std::size_t>(k)];
    switch (mc.kind) {
      case MotorCoordinate::Kind::Scaled:
        qm[k] = S(mc.scale) * q[mc.iq];
        qm_dot[k] = S(mc.scale) * v[mc.iv];
        break;
      case MotorCoordinate::Kind::CosSin:
        qm[k] = atan2(q[mc.iq + 1], q[mc.iq]);
        qm_dot[k] = v[mc.iv];
        break;
      case MotorCoordinate::Kind::Twist: {
        const Eigen::Quaternion<S> quat(q[mc.iq + 6], q[mc.iq + 3], q[mc.iq + 4], q[mc.iq + 5]);
        const auto tw = free_twist<S>(mc.axis.cast<S>(), quat.normalized(), Vector3<S>(v.template segment<3>(mc.iv + 3)));
        qm[k] = tw.first;
        qm_dot[k] = tw.second;
        break;
      }
    }
  }
}

template void motor_angles<double>(const MotorMap&, const VectorX<double>&, const VectorX<double>&, VectorX<double>&,
                                   VectorX<double>&);
template void motor_angles<Dual>(const MotorMap&, const VectorX<Dual>&, const VectorX<Dual>&, VectorX<Dual>&,
                                 VectorX<Dual>&);

Eigen::VectorXd rigid_configuration(const MotorMap& map, const Eigen::VectorXd& qm, const char* fn) {
  if (!map.rigid)
    throw ArgumentError(std::string(fn) + ": the " + map.model_kind + " has no rigid tree robot (gravity "
                        "feed-forward and computed torque need one)");
  const Model& rm = *map.rigid;
  for (int i = 1; i < rm.njoints; ++i)
    if (rm.joints[i].type == JointType::FreeFlyer || rm.joints[i].type == JointType::Planar)
      throw ArgumentError(std::string(fn) + ": the robot has a floating base ('" + rm.names[i] +
                          "'); gravity feed-forward and computed torque need a fixed base");
  Eigen::VectorXd r = Eigen::VectorXd::Zero(rm.nq);
  for (int k = 0; k < map.size(); ++k) {
    const auto& j = rm.joints[map.motors[static_cast<std::size_t>(k)].rigid_joint];
    if (j.type == JointType::RevoluteUnbounded) {
      r[j.idx_q] = std::cos(qm[k]);
      r[j.idx_q + 1] = std::sin(qm[k]);
    } else {
      r[j.idx_q] = qm[k];
    }
  }
  return r;
}

namespace {

void check_trajectory(const MotorMap& map, const std::shared_ptr<const Trajectory>& t, const char* who) {
  if (!t) throw ArgumentError(std::string(who) + ": no desired trajectory");
  if (t->size() != map.size())
    throw ArgumentError(std::string(who) + ": the trajectory has " + std::to_string(t->size()) + " joints, the " +
                        map.model_kind + " " + std::to_string(map.size()) + " motors");
}

}  // namespace

PDController::PDController(const CompliantModel& cm, std::shared_ptr<const Trajectory> desired, bool gravity, bool vff)
    : PDController(motor_map(cm), std::move(desired), gravity, vff) {}
PDController::PDController(const SmallDeformationModel& sm, std::shared_ptr<const Trajectory> desired, bool gravity,
                           bool vff)
    : PDController(motor_map(sm), std::move(desired), gravity, vff) {}
PDController::PDController(const ClosedLinkModel& m, std::shared_ptr<const Trajectory> desired, bool gravity, bool vff)
    : PDController(motor_map(m), std::move(desired), gravity, vff) {}
PDController::PDController(const RigidLoopModel& m, std::shared_ptr<const Trajectory> desired, bool gravity, bool vff)
    : PDController(motor_map(m), std::move(desired), gravity, vff) {}

PDController::PDController(const ContactModel& m, std::shared_ptr<const Trajectory> desired, bool gravity, bool vff)
    : PDController(motor_map(m), std::move(desired), gravity, vff) {}

PDController::PDController(MotorMap map, std::shared_ptr<const Trajectory> desired, bool gravity, bool vff)
    : map_(std::move(map)), desired_(std::move(desired)), gravity_(gravity), velocity_ff_(vff) {
  check_trajectory(map_, desired_, "PDController");
  if (gravity_) {
    rigid_configuration(map_, Eigen::VectorXd::Zero(map_.size()), "PDController(gravity_compensation=True)");
    rigid_data_ = std::make_unique<Data>(*map_.rigid);
  }
  const int n = map_.size();
  kp.resize(n);
  kv.resize(n);
  km.resize(n);
  scale.resize(n);
  for (int k = 0; k < n; ++k) {
    const MotorCoordinate& mc = map_.motors[static_cast<std::size_t>(k)];
    kp[k] = mc.kp;
    kv[k] = mc.kv;
    km[k] = mc.km;
    scale[k] = mc.ratio;
  }
}

namespace {
/// `member` for double (no allocation per call), `local` for other scalars.
template <typename S>
VectorX<S>& scratch(VectorX<S>& local, Eigen::VectorXd& member) {
  if constexpr (std::is_same_v<S, double>) return member;
  else return local;
}
}  // namespace

template <typename S>
void PDController::law(double t, const VectorX<S>& q, const VectorX<S>& v, VectorX<S>& u) {
  const int n = map_.size();
  if (!(t == cached_t_)) {
    desired_->evaluate(t, cached_.q, cached_.qd, cached_.qdd);
    cached_gravity_ = Eigen::VectorXd::Zero(n);
    if (gravity_) {
      const Model& rm = *map_.rigid;
      const Eigen::VectorXd& g = generalized_gravity(rm, *rigid_data_, rigid_configuration(map_, cached_.q, "PDController"));
      for (int k = 0; k < n; ++k)
        cached_gravity_[k] = g[rm.joints[map_.motors[static_cast<std::size_t>(k)].rigid_joint].idx_v] / scale[k];
    }
    cached_t_ = t;
  }
  const TrajectoryPoint& d = cached_;
  VectorX<S> qm_local, qm_dot_local;  // the double law (every right-hand side) reuses the members
  VectorX<S>& qm = scratch(qm_local, qm_);
  VectorX<S>& qm_dot = scratch(qm_dot_local, qm_dot_);
  motor_angles<S>(map_, q, v, qm, qm_dot);
  u.setZero(map_.nu);
  for (int k = 0; k < n; ++k)
    u[map_.motors[static_cast<std::size_t>(k)].input] =
        S(km[k]) * (S(kp[k] * scale[k]) * (S(d.q[k]) - qm[k]) +
                    S(kv[k] * scale[k]) * (S(velocity_ff_ ? d.qd[k] : 0.0) - qm_dot[k])) +
        S(cached_gravity_[k]);
}

void PDController::compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& u) {
  law<double>(t, q, v, u);
}
void PDController::compute(double t, const VectorX<Dual>& q, const VectorX<Dual>& v, VectorX<Dual>& u) {
  law<Dual>(t, q, v, u);
}

ComputedTorqueController::ComputedTorqueController(const CompliantModel& cm, std::shared_ptr<const Trajectory> desired,
                                                   double kp, double kv)
    : ComputedTorqueController(motor_map(cm), std::move(desired), kp, kv) {}
ComputedTorqueController::ComputedTorqueController(const SmallDeformationModel& sm,
                                                   std::shared_ptr<const Trajectory> desired, double kp, double kv)
    : ComputedTorqueController(motor_map(sm), std::move(desired), kp, kv) {}

ComputedTorqueController::ComputedTorqueController(MotorMap map, std::shared_ptr<const Trajectory> desired, double kp,
                                                   double kv)
    : map_(std::move(map)), desired_(std::move(desired)), kp_(kp), kv_(kv), data_(*map_.rigid) {
  check_trajectory(map_, desired_, "ComputedTorqueController");
  rigid_configuration(map_, Eigen::VectorXd::Zero(map_.size()), "ComputedTorqueController");
}

void ComputedTorqueController::compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                       Eigen::VectorXd& u) {
  const TrajectoryPoint d = (*desired_)(t);
  Eigen::VectorXd qm, qm_dot;
  motor_angles<double>(map_, q, v, qm, qm_dot);
  const Eigen::VectorXd a = d.qdd + kv_ * (d.qd - qm_dot) + kp_ * (d.q - qm);
  const Model& rm = *map_.rigid;
  Eigen::VectorXd vr = Eigen::VectorXd::Zero(rm.nv), ar = Eigen::VectorXd::Zero(rm.nv);
  for (int k = 0; k < map_.size(); ++k) {
    const int iv = rm.joints[map_.motors[static_cast<std::size_t>(k)].rigid_joint].idx_v;
    vr[iv] = qm_dot[k];
    ar[iv] = a[k];
  }
  const Eigen::VectorXd tau = rnea(rm, data_, rigid_configuration(map_, qm, "ComputedTorqueController"), vr, ar);
  u = Eigen::VectorXd::Zero(map_.nu);
  for (int k = 0; k < map_.size(); ++k) {
    const MotorCoordinate& mc = map_.motors[static_cast<std::size_t>(k)];
    u[mc.input] = (tau[rm.joints[mc.rigid_joint].idx_v] + mc.reflected_inertia * a[k]) / mc.ratio;
  }
}

}  // namespace flexdyn
