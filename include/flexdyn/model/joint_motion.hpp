// The motion subspace S of a joint applied to velocities and forces:
//   S x  (joint rates -> spatial motion in the joint frame)
//   S^T f (spatial force in the joint frame -> joint generalized force)
// with fast paths for axes along a coordinate axis.
#pragma once
#include "flexdyn/model/joint.hpp"
#include "flexdyn/spatial/inertia.hpp"

namespace flexdyn {

/// Spatial motion S_i x_i of joint i for the joint's slice of the nv-vector x.
template <typename S, typename V>
inline Vector6<S> joint_motion(const JointModelTpl<S>& jm, const Eigen::MatrixBase<V>& x) {
  if (jm.type == JointType::FreeFlyer) return x.template segment<6>(jm.idx_v);
  if (jm.type == JointType::Planar) return jm.S_planar * x.template segment<3>(jm.idx_v);
  const S& r = x[jm.idx_v];
  if (jm.axis_index >= 0) {
    Vector6<S> m = Vector6<S>::Zero();
    m[jm.axis_index + (jm.type == JointType::Prismatic ? 0 : 3)] = r;
    return m;
  }
  return jm.S_col * r;
}

/// S^T f for a 1-DOF joint.
template <typename S>
inline S joint_project(const JointModelTpl<S>& jm, const Vector6<S>& f) {
  if (jm.axis_index >= 0) return f[jm.axis_index + (jm.type == JointType::Prismatic ? 0 : 3)];
  return jm.S_col.dot(f);
}

/// Writes S_i^T f into the joint's slice of the nv-vector tau.
template <typename S, typename V>
inline void joint_project(const JointModelTpl<S>& jm, const Vector6<S>& f,
                          const Eigen::MatrixBase<V>& tau_out) {
  auto& tau = const_cast<Eigen::MatrixBase<V>&>(tau_out);
  if (jm.type == JointType::FreeFlyer) tau.template segment<6>(jm.idx_v) = f;
  else if (jm.type == JointType::Planar) tau.template segment<3>(jm.idx_v) = jm.S_planar.transpose() * f;
  else tau[jm.idx_v] = joint_project(jm, f);
}

/// I * S_i for a 1-DOF joint and a rigid-body inertia.
template <typename S>
inline Vector6<S> inertia_times_subspace(const JointModelTpl<S>& jm, const InertiaTpl<S>& I) {
  if (jm.axis_index >= 0 && jm.type != JointType::Prismatic) return I.times_angular_unit(jm.axis_index);
  return I * jm.S_col;
}

/// Y * S_i for a 1-DOF joint (one column of a 6x6 matrix, or a combination).
template <typename S>
inline Vector6<S> matrix_times_subspace(const JointModelTpl<S>& jm, const Matrix6<S>& Y) {
  if (jm.axis_index >= 0) return Y.col(jm.axis_index + (jm.type == JointType::Prismatic ? 0 : 3));
  if (jm.type == JointType::Prismatic) return Y.template leftCols<3>() * jm.axis;
  return Y.template rightCols<3>() * jm.axis;
}

}  // namespace flexdyn
