// Forward dynamics of robots with compliant joints (SPEC §1.4, seed ch. 8),
// exact finite-rotation formulation (compliant/model.hpp):
//   1. spring, damper and backlash forces of every compliant joint from its
//      local state (link pose relative to the joint frame, rotor angle), O(1) each;
//   2. rotor damping, rotor and joint friction (SPEC §2, regularised: compliance/joint_compliance.hpp),
//      and motor torques;
//   3. the articulated-body algorithm on the augmented tree, O(n).
// The state is the augmented (q, v); its time derivative is (v, ddq) with q
// advanced on the configuration manifold (flexdyn::integrate).
#pragma once
#include "flexdyn/algorithm/aba.hpp"
#include "flexdyn/compliance/joint_spring.hpp"
#include "flexdyn/compliant/model.hpp"
#include "flexdyn/compliant/data.hpp"
#include "flexdyn/model/data.hpp"

namespace flexdyn {

/// Generalized forces of springs, dampers, backlash, rotor damping and motor inputs on the
/// augmented tree, for any scalar: `aug` is cm.augmented (or its cast to S). If `springs` is
/// given (size cm.rigid.njoints) the per-joint results are stored there.
template <typename S>
void compliant_generalized_forces(const CompliantModel& cm, const ModelTpl<S>& aug, const VectorX<S>& q,
                                  const VectorX<S>& v, const VectorX<S>& u, VectorX<S>& tau,
                                  std::vector<JointSpringResult<S>>* springs = nullptr) {
  const char* fn = "compliant_forward_dynamics";
  detail::check_size<S>(q, aug.nq, "q", fn);
  detail::check_size<S>(v, aug.nv, "v", fn);
  detail::check_size<S>(u, cm.nu(), "u", fn);
  tau.setZero(aug.nv);
  for (int i = 1; i < cm.rigid.njoints; ++i) {
    const auto& jr = cm.rigid.joints[i];
    const auto& jl = aug.joints[cm.link_joint[i]];
    if (!cm.compliant[i]) {
      tau.segment(jl.idx_v, jr.nv()) = u.segment(jr.idx_v, jr.nv());
      continue;
    }
    const CompliantJointParams& par = cm.params[i];
    const Vector3<S> axis = jr.axis.template cast<S>();
    const SE3Tpl<S> X = joint_transform(jl, SE3Tpl<S>(), q);  // link pose relative to the joint frame
    const Vector6<S> v_rel = v.template segment<6>(jl.idx_v);
    JointSpringResult<S> r;
    if (cm.rotor_joint[i] < 0) {  // direct drive (motor torque about the axis) or passive
      r = direct_joint_spring<S>(par, axis, X, v_rel);
      tau.template segment<6>(jl.idx_v) = r.tau_link;
      if (par.drive == DriveType::Direct)
        tau.template segment<3>(jl.idx_v + 3) += X.R.transpose() * (axis * u[jr.idx_v]);
    } else {
      const auto& jrot = aug.joints[cm.rotor_joint[i]];
      const S theta = q[jrot.idx_q], theta_dot = v[jrot.idx_v];
      r = jr.type == JointType::Prismatic ? prismatic_joint_spring<S>(par, axis, X, v_rel, theta, theta_dot)
                                          : gear_joint_spring<S>(par, axis, X, v_rel, theta, theta_dot);
      tau.template segment<6>(jl.idx_v) = r.tau_link;
      tau[jrot.idx_v] = r.tau_rotor + u[jr.idx_v] - S(par.rotor_damping) * theta_dot;
      if (par.rotor_friction.active()) {
        const S tf = regularised_friction_torque<S>(par.rotor_friction, theta_dot, par.friction_epsilon);
        tau[jrot.idx_v] += tf;
        r.friction -= tf * theta_dot;
      }
    }
    if (par.joint_friction.active()) {  // in the bearing, on the link's axial rate relative to its parent:
      // a . (R_X w) (revolute) or a . (R_X nu) (prismatic: a force along the axis)
      const bool prismatic = jr.type == JointType::Prismatic;
      const int at = prismatic ? 0 : 3;
      const S rate = axis.dot(X.R * v_rel.template segment<3>(at));
      const S tf = regularised_friction_torque<S>(par.joint_friction, rate, par.friction_epsilon);
      r.friction -= tf * rate;
      tau.template segment<3>(jl.idx_v + at) += X.R.transpose() * (axis * tf);
    }
    if (springs) (*springs)[i] = r;
  }
}

/// Compliant forward dynamics for any scalar (tau is scratch of size nv; result in data.ddq).
template <typename S>
const VectorX<S>& compliant_forward_dynamics(const CompliantModel& cm, const ModelTpl<S>& aug, DataTpl<S>& data,
                                             VectorX<S>& tau, const VectorX<S>& q, const VectorX<S>& v,
                                             const VectorX<S>& u) {
  compliant_generalized_forces<S>(cm, aug, q, v, u, tau);
  return aba(aug, data, q, v, tau);
}


/// Generalized forces on the augmented tree: springs, dampers, backlash, rotor damping, and the
/// motor inputs u (size cm.nu(): rotor torque for gear drive, joint torque for rigid joints).
const Eigen::VectorXd& compliant_generalized_forces(const CompliantModel& cm, CompliantData& cd,
                                                    const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                    const Eigen::VectorXd& u);

/// Accelerations of the augmented tree (result in cd.data.ddq).
const Eigen::VectorXd& compliant_forward_dynamics(const CompliantModel& cm, CompliantData& cd,
                                                  const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                  const Eigen::VectorXd& u);

/// Compliant inverse dynamics (seed ch. 7): the motors follow prescribed motor-side accelerations
/// qdd_motor (size nu: rotor theta_dd = N qdd for gear drive, qdd itself for rigid joints) while
/// the links move under the springs. Given the full state (q, v) — deformations and their rates,
/// rotor angles theta = N q_motor and rates — returns the motor inputs u (cd.u, size nu); the
/// accelerations of every augmented coordinate, including the links' deformation accelerations,
/// are in cd.data.ddq. O(n): hybrid articulated-body dynamics with the rotors prescribed.
const Eigen::VectorXd& compliant_inverse_dynamics(const CompliantModel& cm, CompliantData& cd,
                                                  const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                  const Eigen::VectorXd& qdd_motor);

/// Energy balance at a state: dE/dt = motor_power - dissipation for the exact continuous dynamics.
struct CompliantEnergy {
  double kinetic = 0;      ///< links and rotors
  double gravity = 0;      ///< -sum m g . c
  double elastic = 0;      ///< springs and backlash contacts
  double total = 0;
  double motor_power = 0;  ///< sum u theta_dot (rigid joints: u q_dot)
  double dissipation = 0;  ///< joint dampers, rotor damping and friction
  double friction = 0;     ///< the part of the dissipation the rotor and joint friction take (>= 0)
};
CompliantEnergy compliant_energy(const CompliantModel& cm, CompliantData& cd, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v, const Eigen::VectorXd& u);

}  // namespace flexdyn
