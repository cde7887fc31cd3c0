// The rotation group: exponential and logarithm (rotation vectors) and the
// inverse right Jacobian, templated on the scalar. The logarithm goes through
// the quaternion (angle = 2 atan2(|v|, w)), which stays accurate near 0 and near pi.
#pragma once
#include <Eigen/Geometry>

#include "flexdyn/scalar/scalar_traits.hpp"
#include "flexdyn/spatial/se3.hpp"

namespace flexdyn {

/// exp([w x]) (Rodrigues).
template <typename S>
Matrix3<S> so3_exp(const Vector3<S>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S th2 = w.squaredNorm();
  if (value_of(th2) < 1e-16) {  // second-order series
    return Matrix3<S>::Identity() + skew<S>(w) + S(0.5) * skew<S>(w) * skew<S>(w);
  }
  const S th = sqrt(th2);
  return axis_rotation<S>(Vector3<S>(w / th), cos(th), sin(th));
}

/// Rotation vector of R (|result| in [0, pi]).
template <typename S>
Vector3<S> so3_log(const Matrix3<S>& R) {
  using std::atan2;
  using std::sqrt;
  Eigen::Quaternion<S> q(R);
  if (value_of(q.w()) < 0) q.coeffs() = -q.coeffs();
  const Vector3<S> v = q.vec();
  const S s2 = v.squaredNorm();
  if (value_of(s2) < 1e-24) return S(2) * v / q.w();  // theta ~ 2|v|
  const S s = sqrt(s2);
  const S th = S(2) * atan2(s, q.w());
  return (th / s) * v;
}

/// Inverse of the right Jacobian of SO(3): log(exp(t) exp(e)) = t + Jr^{-1}(t) e + O(e^2).
///   Jr^{-1}(t) = I + 1/2 [t x] + (1/th^2 - (1 + cos th) / (2 th sin th)) [t x]^2.
template <typename S>
Matrix3<S> so3_right_jacobian_inverse(const Vector3<S>& t) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const Matrix3<S> T = skew<S>(t);
  const S th2 = t.squaredNorm();
  S c;
  if (value_of(th2) < 1e-8) c = S(1.0 / 12.0) + th2 / S(720.0);
  else {
    const S th = sqrt(th2);
    c = S(1) / th2 - (S(1) + cos(th)) / (S(2) * th * sin(th));
  }
  return Matrix3<S>::Identity() + S(0.5) * T + c * (T * T);
}

}  // namespace flexdyn
