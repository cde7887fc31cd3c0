// State, and scratch and results, of the compliant closed-link model (closed_chain/closed_link_model.hpp).
// As vectors, the state is the model's configuration q (size m.nq()) and velocity v (m.nv()):
//   q = [r_i (3), quaternion_i (w, x, y, z) for links 1..L;  theta per rotor]
//   v = [v_i (3), w_i (3, link frame) for links 1..L;         theta_dot per rotor]
#pragma once
#include <Eigen/Geometry>

#include "flexdyn/closed_chain/closed_link_model.hpp"
#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

/// State of the compliant closed-link model: per link (index 0, the base, is ignored) the
/// centre-of-mass position r and velocity v (world), the orientation R (world) and angular
/// velocity w (link frame); per rotor its angle theta and rate.
template <typename S>
struct ClosedLinkStateTpl {
  AlignedVector<Vector3<S>> r, v, w;
  AlignedVector<Matrix3<S>> R;
  VectorX<S> theta, theta_dot;

  ClosedLinkStateTpl() = default;
  explicit ClosedLinkStateTpl(const ClosedLinkModel& m)
      : r(static_cast<std::size_t>(m.nlinks() + 1), Vector3<S>::Zero()),
        v(r),
        w(r),
        R(static_cast<std::size_t>(m.nlinks() + 1), Matrix3<S>::Identity()),
        theta(VectorX<S>::Zero(m.nrotors)),
        theta_dot(VectorX<S>::Zero(m.nrotors)) {}
};
using ClosedLinkState = ClosedLinkStateTpl<double>;

/// Results of closed_link_dynamics.
template <typename S>
struct ClosedLinkDataTpl {
  AlignedVector<Vector3<S>> force;   ///< total force on each link (world, without gravity)
  AlignedVector<Vector3<S>> moment;  ///< total moment about the centre of mass (link frame)
  AlignedVector<Vector3<S>> v_dot, w_dot;  ///< link accelerations (world; link frame)
  VectorX<S> theta_ddot;                   ///< rotor accelerations
  AlignedVector<Vector3<S>> d, delta;      ///< per joint: translational and rotational deformation
  VectorX<S> joint_angle;  ///< per joint: theta / N (gear), the free twist (passive, direct)
  VectorX<S> potential, dissipation;       ///< per joint: spring energy (J), damper power (W)

  ClosedLinkDataTpl() = default;
  explicit ClosedLinkDataTpl(const ClosedLinkModel& m) {
    const auto L = static_cast<std::size_t>(m.nlinks() + 1), J = static_cast<std::size_t>(m.njoints());
    force.assign(L, Vector3<S>::Zero());
    moment = v_dot = w_dot = force;
    d.assign(J, Vector3<S>::Zero());
    delta = d;
    theta_ddot = VectorX<S>::Zero(m.nrotors);
    joint_angle = potential = dissipation = VectorX<S>::Zero(m.njoints());
  }
};
using ClosedLinkData = ClosedLinkDataTpl<double>;

/// The state as the configuration and velocity vectors (layout above).
void pack_closed_link_state(const ClosedLinkModel& m, const ClosedLinkState& x, Eigen::VectorXd& q, Eigen::VectorXd& v);

/// The state from the configuration and velocity vectors (quaternions normalised); any scalar.
template <typename S>
ClosedLinkStateTpl<S> unpack_closed_link_state(const ClosedLinkModel& m, const VectorX<S>& q, const VectorX<S>& v) {
  ClosedLinkStateTpl<S> x(m);
  const int L = m.nlinks(), nr = m.nrotors;
  for (int i = 1; i <= L; ++i) {
    const int b = 7 * (i - 1);
    x.r[i] = q.template segment<3>(b);
    Eigen::Quaternion<S> quat(q[b + 3], q[b + 4], q[b + 5], q[b + 6]);
    quat.normalize();
    x.R[i] = quat.toRotationMatrix();
    x.v[i] = v.template segment<3>(6 * (i - 1));
    x.w[i] = v.template segment<3>(6 * (i - 1) + 3);
  }
  x.theta = q.segment(7 * L, nr);
  x.theta_dot = v.segment(6 * L, nr);
  return x;
}

/// The checked double version: sizes and finiteness (ArgumentError naming fn).
ClosedLinkState closed_link_state(const ClosedLinkModel& m, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                  const char* fn = "unpack_closed_link_state");

}  // namespace flexdyn
