// Composite-rigid-body algorithm (RBDA §6.2, Featherstone's HandC.m):
// the joint-space inertia matrix M(q), both triangles filled (data.M), with the armature
// (model/model.hpp) on its diagonal.
#pragma once
#include "flexdyn/config.hpp"
#include "flexdyn/algorithm/check.hpp"
#include "flexdyn/model/joint_motion.hpp"

namespace flexdyn {

/// M(q) by composite rigid bodies, leaves to root. Joints are in depth-first order, so the
/// dofs of joint i's subtree are the contiguous columns [idx_v, idx_v + nv_subtree). For each
/// joint: F = I^c_i S_i (6 x nv_i); row block i of M over the subtree = S_i^T F_subtree;
/// then the whole subtree block of F moves to the parent frame at once.
template <typename S>
const MatrixX<S>& crba(const ModelTpl<S>& model, DataTpl<S>& data,
                       const typename ModelTpl<S>::ConstVectorRef& q) {
  detail::check_data(model, data, "crba");
  detail::check_size<S>(q, model.nq, "q", "crba");
  if (data.M.rows() != model.nv) data.M.setZero(model.nv, model.nv);  // large models (model/data.hpp)
  for (int i = 1; i < model.njoints; ++i) {
    data.liMi[i] = joint_transform(model.joints[i], model.placements[i], q);
    data.Ycrb[i] = model.inertias[i];
  }
  for (int i = model.njoints - 1; i > 0; --i) {
    const auto& jm = model.joints[i];
    const int iv = jm.idx_v, nsub = model.nv_subtree(i);
    auto F = data.Fcrb.middleCols(iv, nsub);  // frame i: own columns, then the descendants'
    if (jm.type == JointType::FreeFlyer) {
      data.Fcrb.template middleCols<6>(iv) = data.Ycrb[i].matrix();
      data.M.block(iv, iv, 6, nsub) = F;
    } else if (jm.type == JointType::Planar) {
      data.Fcrb.template middleCols<3>(iv) = data.Ycrb[i].matrix() * jm.S_planar;
      data.M.block(iv, iv, 3, nsub).noalias() = jm.S_planar.transpose() * F;
    } else {
      data.Fcrb.col(iv) = inertia_times_subspace(jm, data.Ycrb[i]);
      if (jm.axis_index >= 0) {
        data.M.row(iv).segment(iv, nsub) =
            F.row(jm.axis_index + (jm.type == JointType::Prismatic ? 0 : 3));
      } else if (jm.type == JointType::Prismatic) {
        data.M.row(iv).segment(iv, nsub).noalias() = jm.axis.transpose() * F.template topRows<3>();
      } else {
        data.M.row(iv).segment(iv, nsub).noalias() = jm.axis.transpose() * F.template bottomRows<3>();
      }
    }
    const int p = model.parents[i];
    if (p == 0) continue;
    data.Ycrb[p] += data.Ycrb[i].transformed(data.liMi[i]);
    data.liMi[i].act_force_columns(F);
  }
  // the rotors' reflected inertia on the diagonal (only where it is non-zero)
  for (int k = 0; k < model.nv; ++k)
    if (value_of(model.armature[k]) != 0) data.M(k, k) += model.armature[k];
  // Mirror the upper triangle (rows of ancestors over their subtrees' columns).
  for (int c = 0; c < model.nv; ++c)
    for (int r = c + 1; r < model.nv; ++r) data.M(r, c) = data.M(c, r);
  detail::check_result(data.M, "M", "crba");
  return data.M;
}

// double versions are compiled in src/ (see config.hpp)
FLEXDYN_EXTERN_TEMPLATE const MatrixX<double>& crba<double>(const Model&, Data&, const VecRefD&);

}  // namespace flexdyn
