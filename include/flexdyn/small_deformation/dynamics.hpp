// O(n) inverse and forward dynamics of the seed's small-deformation model
// (SPEC §1.3-1.4, seed Figs 7.5 and 8.2; frames and state in
// small_deformation/model.hpp). Every vector is in a link's axis frame;
// p is the parent of link i, R = R_i, Rz = Rz(q_i), z the joint axis.
//
// 1. forward, angular velocities (eq 7.30, first order in delta):
//      y = R^T w_p,   w_i = Rz^T (y - delta x y + delta_dot) + z q_dot
// 2. springs (frame of D_i), seed Fig 7.4 with the axial backlash law:
//      f_i = -(K_t d + B_t d_dot),   n_i = -(K_r e + B_r delta_dot)   (+ z u: direct drive)
//    gear drive: rotor torque tau_r = u - n_z / N - b N q_dot + tau_fr(N q_dot)
//    friction (SPEC §2, regularised: compliance/joint_compliance.hpp): the rotor's tau_fr on its speed
//    N q_dot, the bearing's n_z += tau_fj(q_dot + delta_z_dot) (gear) or tau_fj(q_dot) (direct, passive)
// 3. backward, net force and moment on every link about its origin, its children's springs
//    and rotors included (eq 7.35):
//      F_i = Rz^T f_i - sum_c R_c f_c
//      M_i = Rz^T n_i - sum_c R_c (n_c + (p_hat_c + d_c) x f_c) + rotor terms (below)
//    and the link's accelerations (Newton-Euler of a free body; gravity enters as the base's
//    upward acceleration, the seed's v0_dot = [0 0 g]):
//      w_dot_i = I~^-1 (M_i - c x F_i - w x (I w) + rotors),  a_i = F_i / m - w_dot x c - w x (w x c)
//    a rotor r carried by link i (axis a_r, spin inertia Ia, theta_r_dot = N q_r_dot) adds
//      forward dynamics: -Ia theta_dot w x a_r - a_r tau_r, and I~ = I - Ia a_r a_r^T;
//      inverse dynamics: -Ia theta_dot w x a_r - a_r Ia theta_dd, and I~ = I
// 4. forward, deformation accelerations from the kinematic relations (eqs 7.32, 7.34):
//      y_dot = R^T w_dot_p,  a_p' = R^T a_p
//      theta_dd = tau_r / Ia - z . y_dot  (forward)
//      u = Ia (theta_dd + z . y_dot) + (n_z - tau_fj) / N + b theta_dot - tau_fr  (inverse)
//      s = Rz (w_dot_i + q_dot z x w_i) - y_dot + delta_dot x y + delta x y_dot
//      gear:   delta_dd = s - z q_dd;   direct/passive: q_dd = s_z, delta_dd = (s_x, s_y, 0)
//      d_dd = (1 + [delta x]) Rz a_i - a_p' - y_dot x r - y x (y x r) - 2 y x d_dot,  r = p_hat + d
// No mass matrix, no factorisation: each pass is O(n) and allocation-free.
#pragma once
#include <string>

#include "flexdyn/algorithm/check.hpp"
#include "flexdyn/config.hpp"
#include "flexdyn/compliance/backlash_law.hpp"
#include "flexdyn/small_deformation/data.hpp"
#include "flexdyn/small_deformation/model.hpp"

namespace flexdyn {


enum class SmallDeformationProblem { Forward, Inverse };

namespace detail {

template <typename S>
inline Vector3<S> rot_z(const S& c, const S& s, const Vector3<S>& v) {  // Rz v
  return Vector3<S>(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]);
}
template <typename S>
inline Vector3<S> rot_z_transpose(const S& c, const S& s, const Vector3<S>& v) {  // Rz^T v
  return Vector3<S>(c * v[0] + s * v[1], c * v[1] - s * v[0], v[2]);
}

/// Step 2: spring force and moment of joint i on its link (frame of D_i).
template <typename S>
void small_joint_spring(const SmallDeformationJoint& J, const Vector3<S>& d, const Vector3<S>& delta,
                        const Vector3<S>& d_dot, const Vector3<S>& delta_dot, const S& u, Vector3<S>& f,
                        Vector3<S>& n) {
  f = J.neg_K_t * d + J.neg_B_t * d_dot;
  if (J.drive != DriveType::Gear) {  // the z row and column of K_r, B_r are zero (no axial spring)
    n = J.neg_K_r * delta + J.neg_B_r * delta_dot;
    n[2] = J.drive == DriveType::Direct ? u : S(0);
    return;
  }
  const CompliantJointParams& par = J.params;
  if (par.backlash_law == BacklashLaw::PiecewiseLinear) {
    const S excess = dead_zone<S>(delta[2], par.backlash);
    n = J.neg_K_r * Vector3<S>(delta[0], delta[1], excess);
    if (value_of(excess) == 0.0 && par.backlash > 0) n[2] = S(0);  // inside the clearance: damper only
    n += J.neg_B_r * delta_dot;
  } else {
    const AxialContact<S> ax = axial_contact<S>(par, delta[2], delta_dot[2], J.axial_stiffness, J.axial_damping);
    const Vector3<S> tilt(delta[0], delta[1], S(0)), tilt_rate(delta_dot[0], delta_dot[1], S(0));
    n = J.neg_K_r * tilt + J.neg_B_r * tilt_rate;
    n[2] = -(ax.elastic + ax.damping);
  }
}

/// The bearing's friction moment about the axis on link i (0 without joint friction).
template <typename S>
S small_joint_friction(const SmallDeformationJoint& J, const S& q_dot, const S& delta_z_dot) {
  const CompliantJointParams& par = J.params;
  if (!par.joint_friction.active()) return S(0);
  const S rate = J.drive == DriveType::Gear ? S(q_dot + delta_z_dot) : q_dot;
  return regularised_friction_torque<S>(par.joint_friction, rate, par.friction_epsilon);
}

/// The rotor's friction torque at speed N q_dot (0 without rotor friction).
template <typename S>
S small_rotor_friction(const SmallDeformationJoint& J, const S& q_dot) {
  const CompliantJointParams& par = J.params;
  if (!par.rotor_friction.active()) return S(0);
  return regularised_friction_torque<S>(par.rotor_friction, S(J.gear_ratio) * q_dot, par.friction_epsilon);
}

}  // namespace detail

/// Forward dynamics (input: motor inputs u, size n) or inverse dynamics (input: motor-side
/// accelerations q_dd of the gear-driven joints, size n; entries of passive joints ignored) of
/// the small-deformation model at state (x, xd). Results: d.xdd, and d.u for inverse dynamics.
template <typename S>
const VectorX<S>& small_deformation_dynamics(const SmallDeformationModel& sm, SmallDeformationDataTpl<S>& d,
                                             const VectorX<S>& x, const VectorX<S>& xd, const VectorX<S>& input,
                                             SmallDeformationProblem problem) {
  using std::cos;
  using std::sin;
  const bool inverse = problem == SmallDeformationProblem::Inverse;
  const char* fn = inverse ? "small_deformation_inverse_dynamics" : "small_deformation_forward_dynamics";
  detail::check_size<S>(x, sm.nx(), "x", fn);
  detail::check_size<S>(xd, sm.nx(), "xd", fn);
  detail::check_size<S>(input, sm.n(), inverse ? "qdd" : "u", fn);
  const int nj = sm.n();
  if (static_cast<int>(d.omega.size()) != nj + 1 || d.xdd.size() != sm.nx())
    throw ArgumentError(std::string(fn) + ": data was not created for this model (SmallDeformationData(model))");

  // 1-2: angular velocities and springs
  for (int i = 1; i <= nj; ++i) {
    const SmallDeformationJoint& J = sm.joints[static_cast<std::size_t>(i)];
    const int k = 7 * (i - 1);
    const Vector3<S> dl = x.template segment<3>(k + 4), dl_dot = xd.template segment<3>(k + 4);
    d.cq[i] = cos(x[k]);
    d.sq[i] = sin(x[k]);
    Vector3<S> w_D = dl_dot;  // angular velocity before the joint rotation, D frame
    if (J.parent != 0) {
      d.y[i] = J.R.transpose_times(d.omega[J.parent]);
      w_D += d.y[i] - dl.cross(d.y[i]);
    }
    d.omega[i] = detail::rot_z_transpose(d.cq[i], d.sq[i], w_D);
    d.omega[i][2] += xd[k];
    const S u_in = inverse ? S(0) : input[i - 1];
    detail::small_joint_spring<S>(J, x.template segment<3>(k + 1), dl, xd.template segment<3>(k + 1), dl_dot, u_in,
                                  d.f[i], d.n[i]);
    if (J.drive == DriveType::Gear && !inverse)
      d.tau_rotor[i] = u_in - S(J.inv_gear_ratio) * d.n[i][2] - S(J.rotor_damping_N) * xd[k] +
                       detail::small_rotor_friction<S>(J, xd[k]);
    d.n[i][2] += detail::small_joint_friction<S>(J, xd[k], dl_dot[2]);
    d.F[i] = detail::rot_z_transpose(d.cq[i], d.sq[i], d.f[i]);
    d.M[i] = detail::rot_z_transpose(d.cq[i], d.sq[i], d.n[i]);
  }
  // 3: net loads and link accelerations, leaves to root
  const bool coupled = inverse && sm.has_direct_drive;
  if (coupled)
    for (int i = 1; i <= nj; ++i) d.A[i] = sm.joints[static_cast<std::size_t>(i)].inertia.m.template cast<S>();
  for (int i = nj; i >= 1; --i) {
    const SmallDeformationJoint& J = sm.joints[static_cast<std::size_t>(i)];
    const int k = 7 * (i - 1);
    const Vector3<S>& w = d.omega[i];
    d.rhs[i] = d.M[i] - J.com.cross(d.F[i]) - w.cross(J.inertia * w);
    if (!coupled) {
      d.omega_dot[i] = inverse ? J.inv_inertia_id * d.rhs[i] : J.inv_inertia_fd * d.rhs[i];
      d.a[i] = S(J.inv_mass) * d.F[i] + J.com.cross(d.omega_dot[i]) - J.com.cross(w).cross(w);
    } else {
      // direct drive, prescribed q_dd: z . w_dot_i - g . w_dot_p = q_dd - (delta_dot x y)_z with the
      // deformed axis g = R (z + delta x z) and w_dot_i = A^-1 (rhs + z u)  =>  u = alpha + beta . w_dot_p
      d.A_inv[i] = d.A[i].inverse();
      if (J.drive == DriveType::Direct) {
        const Vector3<S> dl = x.template segment<3>(k + 4), dl_dot = xd.template segment<3>(k + 4);
        const S D = d.A_inv[i](2, 2);
        const S b = input[i - 1] - (dl_dot[0] * d.y[i][1] - dl_dot[1] * d.y[i][0]);
        d.alpha[i] = (b - d.A_inv[i].row(2).dot(d.rhs[i])) / D;
        d.beta[i] = J.R * Vector3<S>(dl[1], -dl[0], S(1)) / D;  // R (z + delta x z) / D
      }
    }
    if (J.parent == 0) continue;
    // the spring of joint i and its rotor load the parent
    const Vector3<S> moment = d.n[i] + J.p_hat.plus(Vector3<S>(x.template segment<3>(k + 1))).cross(d.f[i]);
    d.F[J.parent] -= J.R * d.f[i];
    d.M[J.parent] -= J.R * moment;
    if (J.drive == DriveType::Gear) {
      const S spin = inverse ? S(J.rotor_Ia_N) * input[i - 1] : d.tau_rotor[i];
      d.M[J.parent] += J.rotor_axis.cross(d.omega[J.parent]) * (S(J.rotor_Ia_N) * xd[k]) - J.rotor_axis.scaled(spin);
    } else if (coupled && J.drive == DriveType::Direct) {  // reaction -a u of the motor on the parent
      d.M[J.parent] -= J.rotor_axis.scaled(d.alpha[i]);
      d.A[J.parent] += J.rotor_axis.v.template cast<S>() * d.beta[i].transpose();
    }
  }
  // 4: rotor and deformation accelerations, root to leaves
  for (int i = 1; i <= nj; ++i) {
    const SmallDeformationJoint& J = sm.joints[static_cast<std::size_t>(i)];
    const int k = 7 * (i - 1);
    const Vector3<S> dd = x.template segment<3>(k + 1), dl = x.template segment<3>(k + 4);
    const Vector3<S> dd_dot = xd.template segment<3>(k + 1), dl_dot = xd.template segment<3>(k + 4);
    const S& c = d.cq[i];
    const S& s = d.sq[i];
    const Vector3<S>& w = d.omega[i];
    if (coupled) {
      Vector3<S> m = d.rhs[i];
      if (J.drive == DriveType::Direct) {
        const S u_i = J.parent != 0 ? S(d.alpha[i] + d.beta[i].dot(d.omega_dot[J.parent])) : d.alpha[i];
        d.u[i - 1] = u_i;
        d.n[i][2] += u_i;  // the motor's and the bearing friction's moment
        m[2] += u_i;
      }
      d.omega_dot[i] = d.A_inv[i] * m;
      d.a[i] = S(J.inv_mass) * d.F[i] + J.com.cross(d.omega_dot[i]) - J.com.cross(w).cross(w);
    }
    Vector3<S> ydot = Vector3<S>::Zero(), ap;
    if (J.parent != 0) {
      ydot = J.R.transpose_times(d.omega_dot[J.parent]);
      ap = J.R.transpose_times(d.a[J.parent]);
    } else {
      ap = J.R.transpose_times(Vector3<S>(sm.base_acceleration.cast<S>()));
    }
    // angular: s = Rz (w_dot + q_dot z x w) - y_dot + delta_dot x y + delta x y_dot
    const S qd = xd[k];
    Vector3<S> sv = detail::rot_z(c, s, Vector3<S>(d.omega_dot[i][0] - qd * w[1], d.omega_dot[i][1] + qd * w[0],
                                                   d.omega_dot[i][2]));
    if (J.parent != 0) sv += dl_dot.cross(d.y[i]) + dl.cross(ydot) - ydot;
    S qdd;
    if (J.drive == DriveType::Gear) {
      if (inverse) {
        qdd = input[i - 1];
        const S thdd = S(J.gear_ratio) * qdd;
        const S gear_moment = d.n[i][2] - detail::small_joint_friction<S>(J, qd, dl_dot[2]);
        d.u[i - 1] = S(J.rotor_Ia) * (thdd + ydot[2]) + S(J.inv_gear_ratio) * gear_moment +
                     S(J.rotor_damping_N) * qd - detail::small_rotor_friction<S>(J, qd);
      } else {
        qdd = S(J.inv_gear_ratio) * (S(J.inv_rotor_Ia) * d.tau_rotor[i] - ydot[2]);
      }
      sv[2] -= qdd;
    } else {
      qdd = sv[2];  // inverse dynamics: equals the prescribed q_dd (direct) by construction of u
      sv[2] = S(0);
      if (inverse && J.drive == DriveType::Passive) d.u[i - 1] = S(0);
    }
    d.xdd[k] = qdd;
    d.xdd.template segment<3>(k + 4) = sv;
    // linear: d_dd = (1 + [delta x]) Rz a_i - a_p' - y_dot x r - y x (y x r) - 2 y x d_dot
    const Vector3<S> za = detail::rot_z(c, s, d.a[i]);
    Vector3<S> ddd = za + dl.cross(za) - ap;
    if (J.parent != 0) {
      const Vector3<S> r = J.p_hat.plus(dd);
      const Vector3<S>& yy = d.y[i];
      ddd -= ydot.cross(r) + yy.cross(yy.cross(r) + S(2) * dd_dot);
    }
    d.xdd.template segment<3>(k + 1) = ddd;
  }
  return d.xdd;
}

/// Forward dynamics: state acceleration for motor inputs u (gear: rotor torque; direct: axial torque).
template <typename S>
const VectorX<S>& small_deformation_forward_dynamics(const SmallDeformationModel& sm, SmallDeformationDataTpl<S>& d,
                                                     const VectorX<S>& x, const VectorX<S>& xd,
                                                     const VectorX<S>& u) {
  return small_deformation_dynamics<S>(sm, d, x, xd, u, SmallDeformationProblem::Forward);
}

/// Inverse dynamics (seed ch. 7): motor inputs (d.u) for prescribed motor-side accelerations
/// q_dd (gear-driven and direct-drive joints; passive joints move freely), with the deformation
/// accelerations in d.xdd. With direct-drive joints the motors' torques couple the links: one more
/// O(n) elimination (a 3x3 articulated rotational inertia per link) solves for them.
template <typename S>
const VectorX<S>& small_deformation_inverse_dynamics(const SmallDeformationModel& sm, SmallDeformationDataTpl<S>& d,
                                                     const VectorX<S>& x, const VectorX<S>& xd,
                                                     const VectorX<S>& qdd) {
  small_deformation_dynamics<S>(sm, d, x, xd, qdd, SmallDeformationProblem::Inverse);
  return d.u;
}

FLEXDYN_EXTERN_TEMPLATE const VectorX<double>& small_deformation_dynamics<double>(
    const SmallDeformationModel&, SmallDeformationData&, const VectorX<double>&, const VectorX<double>&,
    const VectorX<double>&, SmallDeformationProblem);

}  // namespace flexdyn
