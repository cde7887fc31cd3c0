// Composite-rigid-body algorithm (RBDA §6.2, Featherstone's HandC.m):
// the joint-space inertia matrix M(q), both triangles filled (data.M).
#pragma once
#include "flexdyn/config.hpp"
#include "flexdyn/algorithm/check.hpp"
#include "flexdyn/model/joint_motion.hpp"

namespace flexdyn {

template <typename S>
const MatrixX<S>& crba(const ModelTpl<S>& model, DataTpl<S>& data,
                       const typename ModelTpl<S>::ConstVectorRef& q) {
  detail::check_data(model, data, "crba");
  detail::check_size<S>(q, model.nq, "q", "crba");
  for (int i = 1; i < model.njoints; ++i) {
    data.liMi[i] = joint_transform(model.joints[i], model.placements[i], q);
    data.Ycrb[i] = model.inertias[i];
  }
  for (int i = model.njoints - 1; i > 0; --i) {
    const auto& jm = model.joints[i];
    const int iv = jm.idx_v, nvi = jm.nv();
    // F = I^c_i S_i, one force column per dof of joint i.
    for (int k = 0; k < nvi; ++k) {
      Vector6<S> s;
      if (jm.type == JointType::FreeFlyer) s = Vector6<S>::Unit(k);
      else s = jm.S_col;
      data.Fcrb.col(iv + k) = data.Ycrb[i] * s;
    }
    // M_ji = S_j^T F, carrying F up the support of i.
    int j = i;
    while (true) {
      const auto& jj = model.joints[j];
      for (int k = 0; k < nvi; ++k) {
        const Vector6<S> Fk = data.Fcrb.col(iv + k);
        if (jj.type == JointType::FreeFlyer) data.M.template block<6, 1>(jj.idx_v, iv + k) = Fk;
        else data.M(jj.idx_v, iv + k) = joint_project(jj, Fk);
      }
      if (model.parents[j] == 0) break;
      for (int k = 0; k < nvi; ++k)
        data.Fcrb.col(iv + k) = data.liMi[j].act_force(Vector6<S>(data.Fcrb.col(iv + k)));
      j = model.parents[j];
    }
    const int p = model.parents[i];
    if (p > 0) data.Ycrb[p] += data.Ycrb[i].transformed(data.liMi[i]);
  }
  // Mirror the computed upper part (M_ji with j an ancestor of i, so j's columns come first).
  for (int c = 0; c < model.nv; ++c)
    for (int r = c + 1; r < model.nv; ++r) data.M(r, c) = data.M(c, r);
  return data.M;
}

// double versions are compiled in src/ (see config.hpp)
FLEXDYN_EXTERN_TEMPLATE const MatrixX<double>& crba<double>(const Model&, Data&, const VecRefD&);

}  // namespace flexdyn
