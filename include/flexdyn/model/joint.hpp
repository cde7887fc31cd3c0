// Joint kinds and their kinematics. A joint is a small tagged struct (no
// visitor machinery): its kind, unit axis, and where its coordinates live in
// q (configuration) and v (velocity).
//
// Configuration layout (Pinocchio's convention, so results compare one-to-one):
//   revolute            q = [theta]                     v = [theta_dot]
//   revolute_unbounded  q = [cos theta, sin theta]      v = [theta_dot]   (URDF "continuous")
//   prismatic           q = [x]                         v = [x_dot]
//   free_flyer          q = [x y z qx qy qz qw]          v = [v_linear; w] in the joint (local) frame
//   planar              q = [x y cos theta sin theta]    v = [vx vy w] in the joint (local) frame
// A planar joint moves in the plane normal to its axis (URDF "planar"): translations along the
// plane's basis (u1, u2) and the rotation about the normal n = axis; for n = +z, u1 = x and u2 = y
// (Pinocchio's JointModelPlanar, which always takes the x-y plane).
#pragma once
#include <cmath>
#include <string>

#include "flexdyn/exception.hpp"
#include "flexdyn/scalar/scalar_traits.hpp"
#include "flexdyn/spatial/se3.hpp"

namespace flexdyn {

enum class JointType { Revolute, RevoluteUnbounded, Prismatic, FreeFlyer, Planar };

inline const char* joint_type_name(JointType t) {
  switch (t) {
    case JointType::Revolute: return "revolute";
    case JointType::RevoluteUnbounded: return "revolute_unbounded";
    case JointType::Prismatic: return "prismatic";
    case JointType::FreeFlyer: return "free_flyer";
    case JointType::Planar: return "planar";
  }
  return "?";
}

inline int joint_nq(JointType t) {
  switch (t) {
    case JointType::RevoluteUnbounded: return 2;
    case JointType::FreeFlyer: return 7;
    case JointType::Planar: return 4;
    default: return 1;
  }
}
inline int joint_nv(JointType t) { return t == JointType::FreeFlyer ? 6 : t == JointType::Planar ? 3 : 1; }

template <typename S>
struct JointModelTpl {
  JointType type = JointType::Revolute;
  Vector3<S> axis = Vector3<S>::UnitZ();  ///< unit axis in the joint frame (1-DOF joints)
  int axis_index = 2;   ///< 0, 1, 2 when the axis is +x, +y, +z (fast path), -1 otherwise
  int idx_q = 0;        ///< first coordinate in q
  int idx_v = 0;        ///< first coordinate in v
  Vector6<S> S_col = Vector6<S>::Zero();  ///< motion subspace of a 1-DOF joint, [linear; angular]
  /// Motion subspace of a planar joint: columns [u1; 0], [u2; 0], [0; n] (zero otherwise).
  Eigen::Matrix<S, 6, 3> S_planar = Eigen::Matrix<S, 6, 3>::Zero();

  int nq() const { return joint_nq(type); }
  int nv() const { return joint_nv(type); }

  static JointModelTpl make(JointType t, const Vector3<S>& unit_axis) {
    JointModelTpl j;
    j.type = t;
    j.axis = unit_axis;
    j.axis_index = -1;
    for (int k = 0; k < 3; ++k)
      if (value_of(unit_axis[k]) == 1.0 && value_of(unit_axis.norm()) == 1.0) j.axis_index = k;
    j.S_col.setZero();
    j.S_planar.setZero();
    if (t == JointType::Prismatic) {
      j.S_col.template head<3>() = unit_axis;
    } else if (t == JointType::Planar) {
      // u1: the x axis (y when n is within 25 degrees of x) projected on the plane; u2 = n x u1
      const Vector3<S> e = std::abs(value_of(unit_axis[0])) < 0.9 ? Vector3<S>::UnitX() : Vector3<S>::UnitY();
      const Vector3<S> u1 = (e - e.dot(unit_axis) * unit_axis).normalized();
      j.S_planar.template block<3, 1>(0, 0) = u1;
      j.S_planar.template block<3, 1>(0, 1) = unit_axis.cross(u1);
      j.S_planar.template block<3, 1>(3, 2) = unit_axis;
    } else if (t != JointType::FreeFlyer) {
      j.S_col.template tail<3>() = unit_axis;
    }
    return j;
  }

  template <typename T>
  JointModelTpl<T> cast() const {
    JointModelTpl<T> j;
    j.type = type;
    j.axis = axis.template cast<T>();
    j.axis_index = axis_index;
    j.idx_q = idx_q;
    j.idx_v = idx_v;
    j.S_col = S_col.template cast<T>();
    j.S_planar = S_planar.template cast<T>();
    return j;
  }
};

/// P * Rot(axis, angle) for an angle given by its cosine c and sine s.
template <typename S>
inline Matrix3<S> rotate_about_axis(const Matrix3<S>& P, const JointModelTpl<S>& j, const S& c,
                                    const S& s) {
  if (j.axis_index < 0) return P * axis_rotation<S>(j.axis, c, s);
  // Rotation about a coordinate axis k: only the two other columns mix.
  const int k = j.axis_index, a = (k + 1) % 3, b = (k + 2) % 3;
  Matrix3<S> R;
  R.col(k) = P.col(k);
  R.col(a) = c * P.col(a) + s * P.col(b);
  R.col(b) = c * P.col(b) - s * P.col(a);
  return R;
}

/// Placement of joint frame i in its parent joint frame: liMi = placement * X_J(q).
template <typename S, typename Q>
inline SE3Tpl<S> joint_transform(const JointModelTpl<S>& j, const SE3Tpl<S>& placement,
                                 const Eigen::MatrixBase<Q>& q) {
  using std::cos;
  using std::sin;
  SE3Tpl<S> M;
  switch (j.type) {
    case JointType::Revolute: {
      const S th = q[j.idx_q];
      M.R = rotate_about_axis<S>(placement.R, j, cos(th), sin(th));
      M.p = placement.p;
      break;
    }
    case JointType::RevoluteUnbounded:
      M.R = rotate_about_axis<S>(placement.R, j, q[j.idx_q], q[j.idx_q + 1]);
      M.p = placement.p;
      break;
    case JointType::Prismatic:
      M.R = placement.R;
      M.p = placement.p + placement.R * (j.axis * q[j.idx_q]);
      break;
    case JointType::Planar:  // placement * Trans(x u1 + y u2) * Rot(n, theta)
      M.R = rotate_about_axis<S>(placement.R, j, q[j.idx_q + 2], q[j.idx_q + 3]);
      M.p = placement.p + placement.R * (j.S_planar.template block<3, 1>(0, 0) * q[j.idx_q] +
                                         j.S_planar.template block<3, 1>(0, 1) * q[j.idx_q + 1]);
      break;
    case JointType::FreeFlyer: {
      const Eigen::Quaternion<S> quat(q[j.idx_q + 6], q[j.idx_q + 3], q[j.idx_q + 4],
                                      q[j.idx_q + 5]);
      const Vector3<S> t = q.template segment<3>(j.idx_q);
      M.R = placement.R * quat.toRotationMatrix();
      M.p = placement.p + placement.R * t;
      break;
    }
  }
  return M;
}

}  // namespace flexdyn
