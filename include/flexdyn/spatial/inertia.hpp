// Rigid-body spatial inertia stored as mass m, centre of mass c and rotational
// inertia I_c about the centre of mass, all in the body frame (RBDA §2.13).
// As a 6x6 matrix acting on [v; w]:
//   [ m 1        -m [c x]              ]
//   [ m [c x]     I_c - m [c x][c x]   ]
#pragma once
#include "flexdyn/scalar/scalar_traits.hpp"
#include "flexdyn/spatial/se3.hpp"

namespace flexdyn {

template <typename S>
struct InertiaTpl {
  S mass = S(0);
  Vector3<S> com = Vector3<S>::Zero();
  Matrix3<S> I_c = Matrix3<S>::Zero();

  InertiaTpl() = default;
  InertiaTpl(const S& m, const Vector3<S>& c, const Matrix3<S>& I) : mass(m), com(c), I_c(I) {}
  static InertiaTpl Zero() { return InertiaTpl(); }

  /// I * [0; e_k]: the momentum of a unit rotation about coordinate axis k.
  Vector6<S> times_angular_unit(int k) const {
    Vector6<S> f;
    const Vector3<S> ek = Vector3<S>::Unit(k);
    f.template head<3>() = mass * ek.cross(com);  // m (v - c x w) with v = 0, w = e_k
    f.template tail<3>() = I_c.col(k) + com.cross(f.template head<3>());
    return f;
  }

  /// Momentum f = I * m of a body moving with spatial velocity m.
  Vector6<S> operator*(const Vector6<S>& m) const {
    Vector6<S> f;
    const auto v = m.template head<3>();
    const auto w = m.template tail<3>();
    f.template head<3>() = mass * (v - com.cross(w));
    f.template tail<3>() = I_c * w + com.cross(f.template head<3>());
    return f;
  }

  /// Sum of two rigid bodies expressed in the same frame (parallel-axis theorem):
  /// m = m1 + m2, c = c2 + (m1/m)(c1 - c2), I_c = I1 + I2 + (m1 m2/m)(|d|^2 1 - d d^T), d = c1 - c2.
  InertiaTpl operator+(const InertiaTpl& b) const {
    InertiaTpl r;
    r.mass = mass + b.mass;
    r.I_c = I_c + b.I_c;
    if (value_of(r.mass) == 0.0) return r;
    const S share = mass / r.mass;  // m1/m in [0, 1]: no reciprocal of a tiny mass to overflow
    const Vector3<S> d = com - b.com;
    r.com = b.com + share * d;
    const S k = share * b.mass;
    const Vector3<S> kd = k * d;
    const S kdd = kd.dot(d);
    r.I_c.noalias() -= kd * d.transpose();
    r.I_c.diagonal().array() += kdd;
    return r;
  }
  InertiaTpl& operator+=(const InertiaTpl& b) { return *this = *this + b; }

  /// The same body expressed in the parent frame of X.
  InertiaTpl transformed(const SE3Tpl<S>& X) const {
    return InertiaTpl(mass, X.R * com + X.p, X.R * I_c * X.R.transpose());
  }

  Matrix6<S> matrix() const {
    Matrix6<S> M;
    const Matrix3<S> cx = skew<S>(com);
    M.template topLeftCorner<3, 3>() = mass * Matrix3<S>::Identity();
    M.template topRightCorner<3, 3>() = -mass * cx;
    M.template bottomLeftCorner<3, 3>() = mass * cx;
    M.template bottomRightCorner<3, 3>() = I_c - mass * cx * cx;
    return M;
  }

  template <typename T>
  InertiaTpl<T> cast() const {
    return InertiaTpl<T>(T(mass), com.template cast<T>(), I_c.template cast<T>());
  }
};

/// A general symmetric 6x6 inertia (e.g. articulated-body inertia) expressed
/// in the child frame of X, re-expressed in the parent frame: X* I X^{-1}.
/// With blocks I = [A B; B^T C] and P = [p x], after rotating by R:
///   A' = A,  B' = B - A P,  C' = C + P B - B^T P - P A P.
template <typename S>
inline Matrix6<S> transform_inertia_matrix(const SE3Tpl<S>& X, const Matrix6<S>& I) {
  const Matrix3<S>& R = X.R;
  const Matrix3<S> A = R * I.template topLeftCorner<3, 3>() * R.transpose();
  const Matrix3<S> B = R * I.template topRightCorner<3, 3>() * R.transpose();
  const Matrix3<S> C = R * I.template bottomRightCorner<3, 3>() * R.transpose();
  const Matrix3<S> P = skew<S>(X.p);
  const Matrix3<S> AP = A * P;
  const Matrix3<S> PB = P * B;
  Matrix6<S> out;
  out.template topLeftCorner<3, 3>() = A;
  out.template topRightCorner<3, 3>() = B - AP;
  out.template bottomLeftCorner<3, 3>() = (B - AP).transpose();
  out.template bottomRightCorner<3, 3>() = C + PB + PB.transpose() - P * AP;
  return out;
}

using Inertia = InertiaTpl<double>;

}  // namespace flexdyn
