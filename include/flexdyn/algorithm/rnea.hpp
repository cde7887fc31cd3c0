// Recursive Newton-Euler inverse dynamics (RBDA §5.3, Featherstone's ID.m):
// tau = M(q) a + C(q, v) v + g(q) - sum_i J_i^T fext_i, with M including the armature
// (model/model.hpp: tau_k += armature_k a_k).
// Gravity enters as a base acceleration a_0 = -g.
#pragma once
#include "flexdyn/config.hpp"
#include "flexdyn/algorithm/check.hpp"
#include "flexdyn/model/joint_motion.hpp"

namespace flexdyn {

namespace detail {
template <typename S>
const VectorX<S>& rnea_impl(const ModelTpl<S>& model, DataTpl<S>& data,
                            const typename ModelTpl<S>::ConstVectorRef& q,
                            const typename ModelTpl<S>::ConstVectorRef& v,
                            const typename ModelTpl<S>::ConstVectorRef& a,
                            const AlignedVector<Vector6<S>>* fext, bool with_gravity = true) {
  check_data(model, data, "rnea");
  check_size<S>(q, model.nq, "q", "rnea");
  check_size<S>(v, model.nv, "v", "rnea");
  check_size<S>(a, model.nv, "a", "rnea");
  if (fext && static_cast<int>(fext->size()) != model.njoints)
    throw ArgumentError("rnea: fext has " + std::to_string(fext->size()) +
                        " entries, expected one per joint (" + std::to_string(model.njoints) + ")");
  if (fext) check_forces(*fext, "rnea");
  data.v[0].setZero();
  if (with_gravity) data.a_gf[0] = -model.gravity;
  else data.a_gf[0].setZero();
  // Forward pass: velocities, accelerations, body forces.
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    const int p = model.parents[i];
    data.liMi[i] = joint_transform(jm, model.placements[i], q);
    const Vector6<S> vJ = joint_motion(jm, v);
    data.v[i] = data.liMi[i].act_inv_motion(data.v[p]);
    data.a_gf[i] = data.liMi[i].act_inv_motion(data.a_gf[p]) + joint_motion(jm, a) +
                   motion_cross<S>(data.v[i], vJ);
    data.v[i] += vJ;
    const InertiaTpl<S>& I = model.inertias[i];
    data.f[i] = I * data.a_gf[i] + force_cross<S>(data.v[i], I * data.v[i]);
    if (fext) data.f[i] -= (*fext)[i];
  }
  // Backward pass: project on the joints, accumulate into parents; the rotors' reflected
  // inertia (armature) adds armature * a per dof (only where it is non-zero).
  for (int i = model.njoints - 1; i > 0; --i) {
    const auto& jm = model.joints[i];
    joint_project(jm, data.f[i], data.tau);
    for (int k = jm.idx_v; k < jm.idx_v + jm.nv(); ++k)
      if (value_of(model.armature[k]) != 0) data.tau[k] += model.armature[k] * a[k];
    const int p = model.parents[i];
    if (p > 0) data.f[p] += data.liMi[i].act_force(data.f[i]);
  }
  check_result(data.tau, "tau", "rnea");
  return data.tau;
}

/// rnea_impl with v = a = 0 and no external forces, without the velocity terms (they vanish): the
/// forward pass carries the gravity acceleration only, f_i = I_i a_g,i (result in data.g).
template <typename S>
const VectorX<S>& gravity_impl(const ModelTpl<S>& model, DataTpl<S>& data,
                               const typename ModelTpl<S>::ConstVectorRef& q) {
  check_data(model, data, "generalized_gravity");
  check_size<S>(q, model.nq, "q", "generalized_gravity");
  data.a_gf[0] = -model.gravity;
  for (int i = 1; i < model.njoints; ++i) {
    data.liMi[i] = joint_transform(model.joints[i], model.placements[i], q);
    data.a_gf[i] = data.liMi[i].act_inv_motion(data.a_gf[model.parents[i]]);
    data.f[i] = model.inertias[i] * data.a_gf[i];
  }
  for (int i = model.njoints - 1; i > 0; --i) {
    joint_project(model.joints[i], data.f[i], data.g);
    const int p = model.parents[i];
    if (p > 0) data.f[p] += data.liMi[i].act_force(data.f[i]);
  }
  check_result(data.g, "g", "generalized_gravity");
  return data.g;
}
}  // namespace detail

/// Joint torques for configuration q, velocity v and acceleration a (result in data.tau).
template <typename S>
const VectorX<S>& rnea(const ModelTpl<S>& model, DataTpl<S>& data,
                       const typename ModelTpl<S>::ConstVectorRef& q,
                       const typename ModelTpl<S>::ConstVectorRef& v,
                       const typename ModelTpl<S>::ConstVectorRef& a) {
  return detail::rnea_impl<S>(model, data, q, v, a, nullptr);
}

/// As rnea, with external spatial forces fext[i] acting on body i, expressed in joint frame i.
template <typename S>
const VectorX<S>& rnea(const ModelTpl<S>& model, DataTpl<S>& data,
                       const typename ModelTpl<S>::ConstVectorRef& q,
                       const typename ModelTpl<S>::ConstVectorRef& v,
                       const typename ModelTpl<S>::ConstVectorRef& a,
                       const AlignedVector<Vector6<S>>& fext) {
  return detail::rnea_impl<S>(model, data, q, v, a, &fext);
}

/// Nonlinear effects C(q, v) v + g(q) = rnea(q, v, 0) (result in data.nle).
template <typename S>
const VectorX<S>& nonlinear_effects(const ModelTpl<S>& model, DataTpl<S>& data,
                                    const typename ModelTpl<S>::ConstVectorRef& q,
                                    const typename ModelTpl<S>::ConstVectorRef& v) {
  detail::check_data(model, data, "nonlinear_effects");
  detail::rnea_impl<S>(model, data, q, v, data.zero_nv, nullptr);
  data.nle = data.tau;
  return data.nle;
}

/// Generalized gravity g(q) = rnea(q, 0, 0) (result in data.g).
template <typename S>
const VectorX<S>& generalized_gravity(const ModelTpl<S>& model, DataTpl<S>& data,
                                      const typename ModelTpl<S>::ConstVectorRef& q) {
  return detail::gravity_impl<S>(model, data, q);
}

// double versions are compiled in src/ (see config.hpp)
FLEXDYN_EXTERN_TEMPLATE const VectorX<double>& rnea<double>(const Model&, Data&, const VecRefD&, const VecRefD&, const VecRefD&);
FLEXDYN_EXTERN_TEMPLATE const VectorX<double>& rnea<double>(const Model&, Data&, const VecRefD&, const VecRefD&, const VecRefD&, const AlignedVector<Vector6<double>>&);
FLEXDYN_EXTERN_TEMPLATE const VectorX<double>& nonlinear_effects<double>(const Model&, Data&, const VecRefD&, const VecRefD&);
FLEXDYN_EXTERN_TEMPLATE const VectorX<double>& generalized_gravity<double>(const Model&, Data&, const VecRefD&);

}  // namespace flexdyn
