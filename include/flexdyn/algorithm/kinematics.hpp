// Forward kinematics: placements (and optionally velocities and accelerations)
// of every joint frame, and placements of every frame.
#pragma once
#include "flexdyn/config.hpp"
#include "flexdyn/model/joint_motion.hpp"
#include "flexdyn/algorithm/check.hpp"

namespace flexdyn {

/// oMi[i] = oMi[parent] * liMi[i] for every joint.
template <typename S>
void forward_kinematics(const ModelTpl<S>& model, DataTpl<S>& data,
                        const typename ModelTpl<S>::ConstVectorRef& q) {
  detail::check_data(model, data, "forward_kinematics");
  detail::check_size<S>(q, model.nq, "q", "forward_kinematics");
  data.oMi[0] = SE3Tpl<S>();
  for (int i = 1; i < model.njoints; ++i) {
    data.liMi[i] = joint_transform(model.joints[i], model.placements[i], q);
    data.oMi[i] = data.oMi[model.parents[i]] * data.liMi[i];
  }
}

/// As above, plus spatial velocities (joint frame): v_i = liMi^{-1} v_parent + S_i qdot_i.
template <typename S>
void forward_kinematics(const ModelTpl<S>& model, DataTpl<S>& data,
                        const typename ModelTpl<S>::ConstVectorRef& q,
                        const typename ModelTpl<S>::ConstVectorRef& v) {
  detail::check_size<S>(v, model.nv, "v", "forward_kinematics");
  forward_kinematics(model, data, q);
  data.v[0].setZero();
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    Vector6<S> vJ;
    vJ = joint_motion(jm, v);
    data.v[i] = data.liMi[i].act_inv_motion(data.v[model.parents[i]]) + vJ;
  }
}

/// As above, plus spatial accelerations (joint frame, without gravity):
/// a_i = liMi^{-1} a_parent + S_i qddot_i + v_i x vJ_i.
template <typename S>
void forward_kinematics(const ModelTpl<S>& model, DataTpl<S>& data,
                        const typename ModelTpl<S>::ConstVectorRef& q,
                        const typename ModelTpl<S>::ConstVectorRef& v,
                        const typename ModelTpl<S>::ConstVectorRef& a) {
  detail::check_size<S>(a, model.nv, "a", "forward_kinematics");
  forward_kinematics(model, data, q, v);
  data.a[0].setZero();
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    Vector6<S> vJ, aJ;
    vJ = joint_motion(jm, v);
    aJ = joint_motion(jm, a);
    data.a[i] = data.liMi[i].act_inv_motion(data.a[model.parents[i]]) + aJ +
                motion_cross<S>(data.v[i], vJ);
  }
}

/// oMf[f] = oMi[parent_joint] * placement, from the oMi of the last forward_kinematics.
template <typename S>
void update_frame_placements(const ModelTpl<S>& model, DataTpl<S>& data) {
  detail::check_data(model, data, "update_frame_placements");
  for (int k = 0; k < model.nframes(); ++k) {
    const auto& fr = model.frames[k];
    data.oMf[k] = data.oMi[fr.parent_joint] * fr.placement;
  }
}

/// Placement of one frame in world, from the oMi of the last forward_kinematics.
template <typename S>
const SE3Tpl<S>& update_frame_placement(const ModelTpl<S>& model, DataTpl<S>& data, int frame) {
  detail::check_data(model, data, "update_frame_placement");
  if (frame < 0 || frame >= model.nframes())
    throw ArgumentError("update_frame_placement: frame index " + std::to_string(frame) +
                        " out of range [0, " + std::to_string(model.nframes()) + ")");
  const auto& fr = model.frames[frame];
  data.oMf[frame] = data.oMi[fr.parent_joint] * fr.placement;
  return data.oMf[frame];
}

// double versions are compiled in src/ (see config.hpp)
FLEXDYN_EXTERN_TEMPLATE void forward_kinematics<double>(const Model&, Data&, const VecRefD&);
FLEXDYN_EXTERN_TEMPLATE void forward_kinematics<double>(const Model&, Data&, const VecRefD&, const VecRefD&);
FLEXDYN_EXTERN_TEMPLATE void forward_kinematics<double>(const Model&, Data&, const VecRefD&, const VecRefD&, const VecRefD&);
FLEXDYN_EXTERN_TEMPLATE void update_frame_placements<double>(const Model&, Data&);

}  // namespace flexdyn
