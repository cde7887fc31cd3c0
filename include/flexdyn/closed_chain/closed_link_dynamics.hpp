// Forward dynamics of a compliant closed-link manipulator (SPEC §1.5, seed ch. 9,
// Fig 9.6): every link is a free body, every joint a 6-DOF spring-dashpot between
// the two links it joins, and the link poses are the state. O(L + J).
//
// For joint j between links ir and it (closed_chain/closed_link_model.hpp):
//   joint frames    C_ir = R_ir F_ir,  p_ir = r_ir + R_ir J_ir           (9.1-9.2, 9.10)
//                   C_it = R_it F_it,  p_it = r_it + R_it J_it           (9.4-9.5, 9.11)
//   deformation     X = (C_ir^T C_it, C_ir^T (p_it - p_ir))              (9.3, 9.12)
//                   with the rotor angle q = theta / N about the axis inside the spring law,
//                   delta = log(Rot(a, q)^T X.R)                          (9.13)
//   rates           d_dot = C_ir^T (p_it_dot - p_ir_dot) - w_ir x d       (9.7)
//                   w_rel = w_it - X.R^T w_ir (joint frames)              (9.14-9.15)
//   forces          the exact-mode spring law of compliance/joint_spring.hpp: minus the
//                   gradient of the spring potential (exactly conservative) plus the dampers,
//                   with the seed's backlash laws (9.8, 9.16-9.18)
//   link totals     the wrench acts on link it at p_it and its opposite on link ir at the same
//                   point, summed over +i and -i                           (9.19-9.22)
//   Newton-Euler    r_dd = F / m + g,  w_dot = I^-1 (N - w x I w) (body frame)  (9.23-9.24)
//   rotors          I_a theta_dd = k_m u - c theta_dot + tau_spring        (9.25)
// Passive joints rotate freely about the axis (the twist of X about a is the joint angle);
// direct-drive joints add the motor torque k_m u about the axis.
// Angular velocities are in the link's own frame; linear velocities are those of the centre
// of mass in the world frame. The rotor angle is relative to link ir and its kinetic energy
// is 1/2 I_a theta_dot^2 (the seed's rotor), so the undamped model conserves
// closed_link_energy() exactly.
#pragma once
#include "flexdyn/config.hpp"
#include "flexdyn/compliance/joint_spring.hpp"
#include "flexdyn/closed_chain/closed_link_data.hpp"
#include "flexdyn/closed_chain/closed_link_model.hpp"
#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

namespace detail {

/// Pose and velocity of joint j's frame on link `link` (9.1-9.2, 9.4-9.5, 9.10-9.11): frame C in
/// the world, velocity of its origin (world), angular velocity of the link in C's axes.
template <typename S>
struct JointSide {
  Matrix3<S> C;
  Vector3<S> p, p_dot, w;
};

/// R F for a constant F (column by column, skipping F's structural zeros and ones).
template <typename S>
Matrix3<S> times_constant(const Matrix3<S>& R, const ConstMat3& F) {
  Matrix3<S> r;
  for (int k = 0; k < 3; ++k) {
    const ConstVec3 f = F.col(k);
    for (int i = 0; i < 3; ++i) r(i, k) = f.dot(Vector3<S>(R.row(i).transpose()));
  }
  return r;
}

/// R c for a constant c.
template <typename S>
Vector3<S> times_constant(const Matrix3<S>& R, const ConstVec3& c) {
  return Vector3<S>(c.dot(Vector3<S>(R.row(0).transpose())), c.dot(Vector3<S>(R.row(1).transpose())),
                    c.dot(Vector3<S>(R.row(2).transpose())));
}

template <typename S>
JointSide<S> joint_side(const ClosedLinkStateTpl<S>& x, int link, const SE3Tpl<double>& F, const ConstMat3& FR,
                        const ConstVec3& Fp) {
  JointSide<S> s;
  if (link == 0) {  // the base: constants
    s.C = F.R.template cast<S>();
    s.p = F.p.template cast<S>();
    s.p_dot.setZero();
    s.w.setZero();
    return s;
  }
  const Matrix3<S>& R = x.R[link];
  const Vector3<S>& w = x.w[link];
  s.C = times_constant<S>(R, FR);
  s.p = x.r[link] + times_constant<S>(R, Fp);
  s.p_dot = x.v[link] + R * Vector3<S>(-Fp.cross<S>(w));
  s.w = FR.transpose_times<S>(w);
  return s;
}

}  // namespace detail

/// Link and rotor accelerations of the compliant closed-link model at state x under motor
/// inputs u (size m.nu(): rotor command for gear drive, axial torque command for direct drive;
/// the torque is k_m u). Results in `out` (v_dot, w_dot, theta_ddot, the joints' deformations,
/// angles and energies), returned.
template <typename S>
const ClosedLinkDataTpl<S>& closed_link_dynamics(const ClosedLinkModel& m, ClosedLinkDataTpl<S>& out,
                                                 const ClosedLinkStateTpl<S>& x, const VectorX<S>& u) {
  const int L = m.nlinks();
  for (int i = 0; i <= L; ++i) {
    out.force[i].setZero();
    out.moment[i].setZero();
  }
  for (int j = 0; j < m.njoints(); ++j) {
    const ClosedLinkJoint& jt = m.joints[j];
    const detail::JointSide<S> a = detail::joint_side<S>(x, jt.ir, jt.frame_ir, jt.R_ir, jt.p_ir);
    const detail::JointSide<S> b = detail::joint_side<S>(x, jt.it, jt.frame_it, jt.R_it, jt.p_it);
    // relative pose and twist of the it-side joint frame in the ir-side one (9.3, 9.7, 9.12, 9.14)
    SE3Tpl<S> X;
    X.R = a.C.transpose() * b.C;
    X.p = a.C.transpose() * (b.p - a.p);
    const Vector3<S> d_dot = a.C.transpose() * (b.p_dot - a.p_dot) - a.w.cross(X.p);
    Vector6<S> v_rel;
    v_rel.template head<3>() = X.R.transpose() * d_dot;
    v_rel.template tail<3>() = b.w - X.R.transpose() * a.w;
    const Vector3<S> axis = jt.axis.template cast<S>();
    // spring-dashpot (9.8, 9.16-9.18)
    JointSpringResult<S> sp;
    if (jt.params.drive == DriveType::Gear) {
      const int k = m.rotor[j];
      sp = gear_joint_spring<S>(jt.params, axis, X, v_rel, x.theta[k], x.theta_dot[k]);
      out.joint_angle[j] = x.theta[k] / S(jt.params.gear_ratio);
      out.theta_ddot[k] = (S(jt.params.motor_constant) * u[m.input[j]] - S(jt.params.rotor_damping) * x.theta_dot[k] +
                           sp.tau_rotor) /
                          S(jt.axis.dot(jt.params.rotor_inertia * jt.axis));  // (9.25)
    } else {
      S phi;
      sp = direct_joint_spring<S>(jt.params, axis, X, v_rel, &phi);
      out.joint_angle[j] = phi;
      if (jt.params.drive == DriveType::Direct)
        sp.tau_link.template tail<3>() += axis * (S(jt.params.motor_constant) * u[m.input[j]]);
    }
    out.d[j] = sp.d;
    out.delta[j] = sp.delta;
    out.potential[j] = sp.potential;
    out.dissipation[j] = sp.dissipation;
    // link totals (9.19-9.22): the wrench (f, n) acts on link it at p_it, its opposite on link ir
    const Vector3<S> f = sp.tau_link.template head<3>(), n = sp.tau_link.template tail<3>();
    const Vector3<S> f_world = b.C * f;
    out.force[jt.it] += f_world;
    out.force[jt.ir] -= f_world;
    const Vector3<S> f_b = jt.R_it * f;
    out.moment[jt.it] += jt.R_it * n + jt.p_it.cross<S>(f_b);
    if (jt.ir != 0) {
      const Vector3<S> f_a = jt.R_ir * Vector3<S>(X.R * f);
      const Vector3<S> arm = jt.p_ir.plus<S>(jt.R_ir * X.p);
      out.moment[jt.ir] -= jt.R_ir * Vector3<S>(X.R * n) + arm.cross(f_a);
    }
  }
  // Newton-Euler per link (9.23-9.24)
  const Vector3<S> g = m.gravity.template cast<S>();
  for (int i = 1; i <= L; ++i) {
    const ClosedLinkBody& body = m.links[i];
    out.v_dot[i] = out.force[i] / S(body.mass) + g;
    const Vector3<S>& w = x.w[i];
    out.w_dot[i] = body.inertia_inverse.template cast<S>() *
                   Vector3<S>(out.moment[i] - w.cross(body.inertia.template cast<S>() * w));
  }
  // finite inputs can still overflow (see algorithm/check.hpp): an error, never an inf or NaN
  bool finite = true;
  for (std::size_t i = 1; i < out.v_dot.size(); ++i)
    for (int k = 0; k < 3; ++k)
      finite = finite && std::isfinite(value_of(out.v_dot[i][k])) && std::isfinite(value_of(out.w_dot[i][k]));
  for (Eigen::Index k = 0; k < out.theta_ddot.size(); ++k) finite = finite && std::isfinite(value_of(out.theta_ddot[k]));
  if (!finite)
    throw ArgumentError("closed_link_dynamics: the accelerations have non-finite entries although the state is "
                        "finite: it is too large for double precision");
  return out;
}

/// Kinetic energy of the links and rotors, gravitational and spring potential energy (J).
template <typename S>
S closed_link_energy(const ClosedLinkModel& m, ClosedLinkDataTpl<S>& work, const ClosedLinkStateTpl<S>& x) {
  closed_link_dynamics<S>(m, work, x, VectorX<S>::Zero(m.ninputs));
  S E = work.potential.sum();
  for (int i = 1; i <= m.nlinks(); ++i) {
    const ClosedLinkBody& b = m.links[i];
    E += S(0.5 * b.mass) * x.v[i].squaredNorm() + S(0.5) * x.w[i].dot(b.inertia.template cast<S>() * x.w[i]) -
         S(b.mass) * m.gravity.template cast<S>().dot(x.r[i]);
  }
  for (int j = 0; j < m.njoints(); ++j) {
    const int k = m.rotor[j];
    if (k < 0) continue;
    const double Ia = m.joints[j].axis.dot(m.joints[j].params.rotor_inertia * m.joints[j].axis);
    E += S(0.5 * Ia) * x.theta_dot[k] * x.theta_dot[k];
  }
  return E;
}

FLEXDYN_EXTERN_TEMPLATE const ClosedLinkData& closed_link_dynamics<double>(const ClosedLinkModel&, ClosedLinkData&,
                                                                          const ClosedLinkState&, const VectorX<double>&);

/// Per joint: theta / N (gear) or the free twist (passive, direct drive) at the configuration q
/// (closed_chain/closed_link_data.hpp); work is scratch.
Eigen::VectorXd closed_link_joint_angles(const ClosedLinkModel& m, ClosedLinkData& work, const Eigen::VectorXd& q);

/// World placement of frame `frame` of the model (ClosedLinkModel::frames) at state x.
SE3 closed_link_frame_placement(const ClosedLinkModel& m, const ClosedLinkState& x, int frame);

}  // namespace flexdyn
