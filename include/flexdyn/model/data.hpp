// Data: every intermediate and result of the algorithms for one Model.
// Sized once at construction; algorithm calls do not allocate (but crba's first call on a model
// above kPreallocatedMassMatrix dofs, which allocates the mass matrix).
#pragma once
#include "flexdyn/model/model.hpp"
#include "flexdyn/spatial/motion.hpp"

namespace flexdyn {

/// Models up to this many dofs get their dense mass matrix (nv x nv) with their Data (128 MB of
/// doubles at the limit); crba allocates it for larger ones.
constexpr int kPreallocatedMassMatrix = 4096;

template <typename S>
struct DataTpl {
  using Scalar = S;

  // Kinematics, one entry per joint (index 0: universe)
  AlignedVector<SE3Tpl<S>> liMi;   ///< joint frame in parent joint frame
  AlignedVector<SE3Tpl<S>> oMi;    ///< joint frame in world
  AlignedVector<SE3Tpl<S>> oMf;    ///< frame placements in world (per frame)
  AlignedVector<Vector6<S>> v;     ///< spatial velocity, joint frame
  AlignedVector<Vector6<S>> a;     ///< spatial acceleration, joint frame (without gravity)
  AlignedVector<Vector6<S>> a_gf;  ///< spatial acceleration including -gravity, joint frame
  AlignedVector<Vector6<S>> f;     ///< spatial force transmitted by each joint, joint frame

  // Articulated-body algorithm
  AlignedVector<Matrix6<S>> Yaba;  ///< articulated-body inertia, joint frame
  AlignedVector<Vector6<S>> pA;    ///< articulated bias force, joint frame
  AlignedVector<Vector6<S>> c;     ///< velocity-product acceleration v x vJ
  Matrix6X<S> U;                   ///< Yaba * S per dof
  MatrixX<S> Dinv;                 ///< (S^T Yaba S)^{-1} blocks, nv x 6 (first nv_j columns used)
  VectorX<S> u;                    ///< tau - S^T pA per dof

  // Composite rigid bodies
  AlignedVector<InertiaTpl<S>> Ycrb;
  Matrix6X<S> Fcrb;                ///< composite force columns, 6 x nv

  // Results
  VectorX<S> tau;   ///< joint torques (RNEA)
  VectorX<S> nle;   ///< nonlinear effects C(q, v) v + g(q)
  VectorX<S> g;     ///< generalized gravity
  VectorX<S> ddq;   ///< joint accelerations (ABA)
  /// Joint-space inertia matrix (CRBA), both triangles filled. Allocated with the Data up to
  /// kPreallocatedMassMatrix dofs; above, by the first crba call (so the O(n) algorithms run on a
  /// 100,000-dof chain without the 80 GB of its dense M).
  MatrixX<S> M;
  VectorX<S> zero_nv;  ///< a zero nv-vector (argument for v = 0 or a = 0; never written)
  Matrix6X<S> J;    ///< joint Jacobians in the world frame (compute_joint_jacobians)

  DataTpl() = default;
  explicit DataTpl(const ModelTpl<S>& model) {
    const std::size_t nj = static_cast<std::size_t>(model.njoints);
    liMi.assign(nj, SE3Tpl<S>());
    oMi.assign(nj, SE3Tpl<S>());
    oMf.assign(model.frames.size(), SE3Tpl<S>());
    v.assign(nj, Vector6<S>::Zero());
    a.assign(nj, Vector6<S>::Zero());
    a_gf.assign(nj, Vector6<S>::Zero());
    f.assign(nj, Vector6<S>::Zero());
    Yaba.assign(nj, Matrix6<S>::Zero());
    pA.assign(nj, Vector6<S>::Zero());
    c.assign(nj, Vector6<S>::Zero());
    Ycrb.assign(nj, InertiaTpl<S>());
    U = Matrix6X<S>::Zero(6, model.nv);
    Dinv = MatrixX<S>::Zero(model.nv, 6);
    u = VectorX<S>::Zero(model.nv);
    Fcrb = Matrix6X<S>::Zero(6, model.nv);
    tau = VectorX<S>::Zero(model.nv);
    nle = VectorX<S>::Zero(model.nv);
    g = VectorX<S>::Zero(model.nv);
    ddq = VectorX<S>::Zero(model.nv);
    if (model.nv <= kPreallocatedMassMatrix) M = MatrixX<S>::Zero(model.nv, model.nv);
    zero_nv = VectorX<S>::Zero(model.nv);
    J = Matrix6X<S>::Zero(6, model.nv);
  }

  /// True when this Data was made for a model of this shape.
  bool fits(const ModelTpl<S>& model) const {
    return liMi.size() == static_cast<std::size_t>(model.njoints) &&
           oMf.size() == model.frames.size() && tau.size() == model.nv;
  }
};

using Data = DataTpl<double>;

}  // namespace flexdyn
