// Spring-dashpot and backlash of one gear-driven compliant joint in the exact
// (finite-rotation) formulation of compliant/model.hpp.
//
// Inputs: the link pose X = (R_X, p_X) relative to the parent-side joint frame C,
// the link's relative twist v_rel = [nu; w] in the link frame, the rotor angle
// theta and rate. With q = theta / N and J = Rot(a, q):
//   deformation      R_D = R_X J^T,  d = p_X,  delta = log(R_D)
//   deformation rate w_D = J (w - (theta_dot / N) a)   (angular, D frame)
//                    d_dot = R_X nu                   (frame C)
//   potential        V = 1/2 d^T K_t d + V_r(delta)
//   rotational V_r   PiecewiseLinear: 1/2 e^T K_r e, e = delta - a (delta_a - dz(delta_a)),
//                    dz the dead zone of half-width b (SPEC §1.3, Fig 7.4);
//                    Hertz / ContinuousTorque: 1/2 e_p^T K_r e_p (e_p = delta - a delta_a)
//                    plus an axial law (see BacklashLaw).
// The potential's gradient with respect to a body-frame rotation of D is
// Jr(delta)^{-T} dV/d delta (SPEC §1.4: the moment -Jr^{-T} K delta, exactly
// conservative for anisotropic K). Dampers act on d_dot and w_D.
// Generalized forces (minus the gradients, mapped through D = X J^{-1}):
//   on the link's free-flyer coordinates  tau_link  = -[J^T g_lin; J^T g_ang]
//   on the rotor                          tau_rotor = (1/N) a . g_ang
// with g_lin = R_D^T (K_t d + B_t d_dot) and g_ang the rotational gradient plus damping.
#pragma once
#include <cmath>

#include "flexdyn/compliance/backlash_law.hpp"
#include "flexdyn/scalar/scalar_traits.hpp"
#include "flexdyn/spatial/so3.hpp"

namespace flexdyn {

template <typename S>
struct JointSpringResult {
  Vector6<S> tau_link = Vector6<S>::Zero();  ///< generalized force on the link's free-flyer coordinates
  S tau_rotor = S(0);                        ///< generalized force on the rotor angle (gear spring)
  S potential = S(0);                        ///< stored elastic energy (J)
  S dissipation = S(0);  ///< power of the dampers (W): >= 0, except where ContinuousTorque clamps
  S friction = S(0);     ///< power the rotor and joint friction take out (W), >= 0 (compliant/dynamics.hpp)
  Vector3<S> d = Vector3<S>::Zero();         ///< translational deformation (frame C)
  Vector3<S> delta = Vector3<S>::Zero();     ///< rotational deformation (rotation vector)
  Vector3<S> moment = Vector3<S>::Zero();    ///< elastic + damping moment on the link, frame D
  Vector3<S> force = Vector3<S>::Zero();     ///< elastic + damping force on the link, frame C
};


template <typename S>
JointSpringResult<S> gear_joint_spring(const CompliantJointParams& par, const Vector3<S>& a,
                                       const SE3Tpl<S>& X, const Vector6<S>& v_rel, const S& theta,
                                       const S& theta_dot) {
  using std::cos;
  using std::pow;
  using std::sin;
  JointSpringResult<S> r;
  const S N(par.gear_ratio);
  const S q = theta / N;
  const Matrix3<S> R_J = axis_rotation<S>(a, cos(q), sin(q));
  const Matrix3<S> R_D = X.R * R_J.transpose();
  r.d = X.p;
  r.delta = so3_log<S>(R_D);
  const Vector3<S> w_D = R_J * (v_rel.template tail<3>() - (theta_dot / N) * a);
  const Vector3<S> d_dot = X.R * v_rel.template head<3>();

  // translational spring-dashpot (frame C)
  const Matrix3<S> K_t = par.K_t.template cast<S>(), B_t = par.B_t.template cast<S>();
  const Vector3<S> Kd = K_t * r.d, Bd = B_t * d_dot;
  r.potential = S(0.5) * r.d.dot(Kd);
  r.dissipation = d_dot.dot(Bd);
  const Vector3<S> g_lin = R_D.transpose() * (Kd + Bd);

  // rotational spring with backlash about the axis, gradient in delta coordinates
  const Matrix3<S> K_r = par.K_r.template cast<S>(), B_r = par.B_r.template cast<S>();
  const Matrix3<S> Jr_inv = so3_right_jacobian_inverse<S>(r.delta);
  const S delta_a = a.dot(r.delta);
  Vector3<S> m_delta;       // dV_r / d delta
  Vector3<S> damping_D;     // damping moment, D frame
  if (par.backlash_law == BacklashLaw::PiecewiseLinear) {
    const S excess = detail::dead_zone<S>(delta_a, par.backlash);
    const Vector3<S> e = r.delta - a * (delta_a - excess);
    const Vector3<S> Ke = K_r * e;
    r.potential += S(0.5) * e.dot(Ke);
    const bool inside = value_of(excess) == 0.0 && par.backlash > 0;
    m_delta = inside ? Vector3<S>(Ke - a * a.dot(Ke)) : Ke;  // P^T K e, P = 1 - (1 - dz') a a^T
    damping_D = B_r * w_D;                                   // the damper acts inside the gap too
  } else {
    const Matrix3<S> Pp = Matrix3<S>::Identity() - a * a.transpose();
    const Vector3<S> e = Pp * r.delta;
    const Vector3<S> Ke = K_r * e;
    r.potential += S(0.5) * e.dot(Ke);
    m_delta = Pp * Ke;
    damping_D = Pp * (B_r * (Pp * w_D));
    const S rate_a = a.dot(Jr_inv * w_D);  // d(delta_a)/dt
    const Eigen::Vector3d ad(value_of(a[0]), value_of(a[1]), value_of(a[2]));
    const AxialContact<S> ax = axial_contact<S>(par, delta_a, rate_a, ad.dot(par.K_r * ad), ad.dot(par.B_r * ad));
    const S axial_elastic = ax.elastic, axial_damping = ax.damping;
    r.potential += ax.potential;
    m_delta += a * axial_elastic;
    // the axial damping acts on delta_a: its moment in D frame is Jr^{-T} a c_a
    damping_D += Jr_inv.transpose() * (a * axial_damping);  // power: rate_a * axial_damping
  }
  const Vector3<S> g_ang = Jr_inv.transpose() * m_delta + damping_D;
  r.dissipation += w_D.dot(damping_D);
  r.moment = -g_ang;
  r.force = -(Kd + Bd);
  r.tau_link.template head<3>() = -(R_J.transpose() * g_lin);
  r.tau_link.template tail<3>() = -(R_J.transpose() * g_ang);
  r.tau_rotor = a.dot(g_ang) / N;
  return r;
}

/// Direct-drive and passive compliant joints: the rotation about the axis is free (the motor
/// torque acts there directly); the bearing keeps translational springs and tilt springs.
/// The free axial angle phi is the twist of X about a (swing-twist split R_X = R_s Rot(a, phi)),
/// so delta = log R_s is perpendicular to a. With the in-plane rotational stiffness isotropic
/// (checked when the model is built) dV/dphi = 0 and the gear-drive gradient at q = phi is exact.
template <typename S>
JointSpringResult<S> direct_joint_spring(const CompliantJointParams& par, const Vector3<S>& a,
                                         const SE3Tpl<S>& X, const Vector6<S>& v_rel, S* phi_out = nullptr) {
  using std::atan2;
  const Eigen::Quaternion<S> quat(X.R);
  const S phi = S(2) * atan2(a.dot(quat.vec()), quat.w());
  if (phi_out) *phi_out = phi;
  CompliantJointParams bearing = par;
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - Eigen::Vector3d(value_of(a[0]), value_of(a[1]), value_of(a[2])) *
                                                              Eigen::Vector3d(value_of(a[0]), value_of(a[1]), value_of(a[2])).transpose();
  bearing.K_r = P * par.K_r * P;  // no axial spring or damper
  bearing.B_r = P * par.B_r * P;
  bearing.gear_ratio = 1.0;
  bearing.backlash = 0.0;
  bearing.backlash_law = BacklashLaw::PiecewiseLinear;
  JointSpringResult<S> r = gear_joint_spring<S>(bearing, a, X, v_rel, phi, S(0));
  r.tau_rotor = S(0);
  return r;
}

/// Gear-driven compliant prismatic joint (a rotor on a lead screw, N rad per m: q = theta / N in m).
/// The link pose is X = D J(q) with J(q) = (1, a q), so D = (R_X, d), d = p_X - R_X a q (frame C),
/// delta = log R_X. The gear spring (and its clearance) is the axial component a . d of the
/// translational spring; the rotational spring has no clearance. Virtual work gives
///   on the link   tau_nu = -R_X^T g_d,  tau_w = -(R_X^T g_d) x (a q) - g_w
///   on the rotor  tau_theta = a . (R_X^T g_d) / N
/// with g_d = dV/dd + B_t d_dot and g_w = Jr(delta)^-T K_r delta + B_r w.
template <typename S>
JointSpringResult<S> prismatic_joint_spring(const CompliantJointParams& par, const Vector3<S>& a,
                                            const SE3Tpl<S>& X, const Vector6<S>& v_rel, const S& theta,
                                            const S& theta_dot) {
  JointSpringResult<S> r;
  const S N(par.gear_ratio);
  const S q = theta / N, q_dot = theta_dot / N;
  const Vector3<S> aq = a * q;
  const Vector3<S> nu = v_rel.template head<3>(), w = v_rel.template tail<3>();
  r.d = X.p - X.R * aq;
  r.delta = so3_log<S>(X.R);
  const Vector3<S> d_dot = X.R * (nu + aq.cross(w) - a * q_dot);
  const Matrix3<S> K_t = par.K_t.template cast<S>(), B_t = par.B_t.template cast<S>();
  const S d_a = a.dot(r.d);
  Vector3<S> g_el, g_damp;
  if (par.backlash_law == BacklashLaw::PiecewiseLinear) {
    const S excess = detail::dead_zone<S>(d_a, par.backlash);
    const Vector3<S> e = r.d - a * (d_a - excess);
    const Vector3<S> Ke = K_t * e;
    r.potential = S(0.5) * e.dot(Ke);
    const bool inside = value_of(excess) == 0.0 && par.backlash > 0;
    g_el = inside ? Vector3<S>(Ke - a * a.dot(Ke)) : Ke;
    g_damp = B_t * d_dot;
  } else {
    const Matrix3<S> Pp = Matrix3<S>::Identity() - a * a.transpose();
    const Vector3<S> Ke = K_t * (Pp * r.d);
    r.potential = S(0.5) * (Pp * r.d).dot(Ke);
    g_el = Pp * Ke;
    g_damp = Pp * (B_t * (Pp * d_dot));
    const Eigen::Vector3d ad(value_of(a[0]), value_of(a[1]), value_of(a[2]));
    const AxialContact<S> ax = axial_contact<S>(par, d_a, a.dot(d_dot), ad.dot(par.K_t * ad), ad.dot(par.B_t * ad));
    g_el += a * ax.elastic;
    g_damp += a * ax.damping;
    r.potential += ax.potential;
  }
  const Vector3<S> g_d = g_el + g_damp;
  r.dissipation = d_dot.dot(g_damp);
  const Matrix3<S> K_r = par.K_r.template cast<S>(), B_r = par.B_r.template cast<S>();
  const Vector3<S> Kd = K_r * r.delta, Bw = B_r * w;
  r.potential += S(0.5) * r.delta.dot(Kd);
  r.dissipation += w.dot(Bw);
  const Vector3<S> g_w = so3_right_jacobian_inverse<S>(r.delta).transpose() * Kd + Bw;
  const Vector3<S> gb = X.R.transpose() * g_d;
  r.tau_link.template head<3>() = -gb;
  r.tau_link.template tail<3>() = -gb.cross(aq) - g_w;
  r.tau_rotor = a.dot(gb) / N;
  r.moment = -g_w;
  r.force = -g_d;
  return r;
}

}  // namespace flexdyn
