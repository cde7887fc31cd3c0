// The free twist of a direct-drive or passive compliant joint of the exact model
// (compliant/model.hpp): the link pose relative to the joint frame, R_X = exp(delta) R_a(q),
// split into the rotation q about the joint axis a and the swing delta perpendicular to a (the
// small-deformation model's coordinates, small_deformation/model.hpp). For gear-driven joints
// q is the rotor's angle over N instead, and delta keeps its axial component (the gear twist).
#pragma once
#include <cmath>
#include <utility>

#include <Eigen/Geometry>

#include "flexdyn/spatial/so3.hpp"

namespace flexdyn {

/// q = 2 atan2(a . vec(quat), w(quat)), quat the unit quaternion of R_X.
template <typename S>
S free_twist_angle(const Vector3<S>& a, const Vector3<S>& quat_vec, const S& quat_w) {
  using std::atan2;
  return S(2) * atan2(a.dot(quat_vec), quat_w);
}

/// Its rate for the link's angular velocity w relative to the joint frame (link axes):
/// q_dot = a . (Jr^-1(delta) R_a(q) w) / a . (Jr^-1(delta) a), the rate that keeps delta perpendicular to a.
template <typename S>
S free_twist_rate(const Vector3<S>& a, const Matrix3<S>& R_J, const Matrix3<S>& Jr_inv, const Vector3<S>& w) {
  return a.dot(Jr_inv * (R_J * w)) / a.dot(Jr_inv * a);
}

/// (q, q_dot) of the free twist from the link pose's quaternion (x, y, z, w) and angular velocity.
template <typename S>
std::pair<S, S> free_twist(const Vector3<S>& a, const Eigen::Quaternion<S>& quat, const Vector3<S>& w) {
  using std::cos;
  using std::sin;
  const S q = free_twist_angle<S>(a, quat.vec(), quat.w());
  const Matrix3<S> R_J = axis_rotation<S>(a, cos(q), sin(q));
  const Vector3<S> delta = so3_log<S>(Matrix3<S>(quat.toRotationMatrix() * R_J.transpose()));
  return {q, free_twist_rate<S>(a, R_J, so3_right_jacobian_inverse<S>(delta), w)};
}

}  // namespace flexdyn
