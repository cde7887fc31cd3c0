// Rigid transforms: SE3 {R, p} maps coordinates in a child frame to its parent:
// x_parent = R x_child + p. Spatial actions follow Featherstone's transforms
// written in the structured form (no 6x6 matrices).
#pragma once
#include <Eigen/Geometry>

#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

template <typename S>
struct SE3Tpl {
  Matrix3<S> R = Matrix3<S>::Identity();
  Vector3<S> p = Vector3<S>::Zero();

  SE3Tpl() = default;
  SE3Tpl(const Matrix3<S>& R_, const Vector3<S>& p_) : R(R_), p(p_) {}
  static SE3Tpl Identity() { return SE3Tpl(); }

  SE3Tpl operator*(const SE3Tpl& b) const { return SE3Tpl(R * b.R, p + R * b.p); }
  SE3Tpl inverse() const {
    SE3Tpl r;
    r.R = R.transpose();
    r.p = -(r.R * p);
    return r;
  }
  /// this^{-1} * b
  SE3Tpl act_inv(const SE3Tpl& b) const {
    const Matrix3<S> Rt = R.transpose();
    return SE3Tpl(Rt * b.R, Rt * (b.p - p));
  }

  /// Motion expressed in the child frame -> parent frame.
  Vector6<S> act_motion(const Vector6<S>& m) const {
    Vector6<S> r;
    r.template tail<3>() = R * m.template tail<3>();
    r.template head<3>() = R * m.template head<3>() + p.cross(r.template tail<3>());
    return r;
  }
  /// Motion expressed in the parent frame -> child frame.
  Vector6<S> act_inv_motion(const Vector6<S>& m) const {
    Vector6<S> r;
    r.template head<3>() = R.transpose() * (m.template head<3>() - p.cross(m.template tail<3>()));
    r.template tail<3>() = R.transpose() * m.template tail<3>();
    return r;
  }
  /// Force expressed in the child frame -> parent frame.
  Vector6<S> act_force(const Vector6<S>& f) const {
    Vector6<S> r;
    r.template head<3>() = R * f.template head<3>();
    r.template tail<3>() = R * f.template tail<3>() + p.cross(r.template head<3>());
    return r;
  }
  /// Force expressed in the parent frame -> child frame.
  Vector6<S> act_inv_force(const Vector6<S>& f) const {
    Vector6<S> r;
    r.template head<3>() = R.transpose() * f.template head<3>();
    r.template tail<3>() = R.transpose() * (f.template tail<3>() - p.cross(f.template head<3>()));
    return r;
  }

  /// Force columns (a 6 x k block, child frame) re-expressed in the parent frame, in place.
  template <typename Block>
  void act_force_columns(Block&& F) const {
    for (Eigen::Index k = 0; k < F.cols(); ++k) {
      const Vector3<S> f = R * F.col(k).template head<3>();
      const Vector3<S> n = R * F.col(k).template tail<3>() + p.cross(f);
      F.col(k).template head<3>() = f;
      F.col(k).template tail<3>() = n;
    }
  }

  /// 4x4 homogeneous matrix.
  Eigen::Matrix<S, 4, 4> homogeneous() const {
    Eigen::Matrix<S, 4, 4> T = Eigen::Matrix<S, 4, 4>::Identity();
    T.template topLeftCorner<3, 3>() = R;
    T.template topRightCorner<3, 1>() = p;
    return T;
  }

  template <typename T>
  SE3Tpl<T> cast() const {
    return SE3Tpl<T>(R.template cast<T>(), p.template cast<T>());
  }
};

/// Rotation about a unit axis by the angle whose cosine and sine are c, s
/// (Rodrigues: R = c I + s [a x] + (1 - c) a a^T).
template <typename S>
inline Matrix3<S> axis_rotation(const Vector3<S>& a, const S& c, const S& s) {
  const S t = S(1) - c;
  Matrix3<S> R;
  const S xy = t * a[0] * a[1], xz = t * a[0] * a[2], yz = t * a[1] * a[2];
  const S sx = s * a[0], sy = s * a[1], sz = s * a[2];
  R << c + t * a[0] * a[0], xy - sz, xz + sy,
       xy + sz, c + t * a[1] * a[1], yz - sx,
       xz - sy, yz + sx, c + t * a[2] * a[2];
  return R;
}

/// Rotation matrix from roll-pitch-yaw (URDF: R = Rz(yaw) Ry(pitch) Rx(roll)).
inline Matrix3<double> rpy_rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

using SE3 = SE3Tpl<double>;

}  // namespace flexdyn
