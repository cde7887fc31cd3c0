// Joint and frame Jacobians. J maps v to the spatial velocity of a frame:
//   World:               [v_O; w] in world axes, v_O the velocity of the body point at the world origin
//   Local:               [v_f; w] in the frame's own axes, v_f the velocity of the frame origin
//   LocalWorldAligned:   [v_f; w] in world axes
// (the same three conventions as Pinocchio's WORLD, LOCAL, LOCAL_WORLD_ALIGNED).
#pragma once
#include "flexdyn/config.hpp"
#include "flexdyn/algorithm/kinematics.hpp"

namespace flexdyn {

enum class ReferenceFrame { World, Local, LocalWorldAligned };

/// Forward kinematics, then the world-frame Jacobian column of every dof (data.J).
template <typename S>
const Matrix6X<S>& compute_joint_jacobians(const ModelTpl<S>& model, DataTpl<S>& data,
                                           const typename ModelTpl<S>::ConstVectorRef& q) {
  forward_kinematics(model, data, q);
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    if (jm.type == JointType::FreeFlyer) {
      for (int k = 0; k < 6; ++k)
        data.J.col(jm.idx_v + k) = data.oMi[i].act_motion(Vector6<S>::Unit(k));
    } else if (jm.type == JointType::Planar) {
      for (int k = 0; k < 3; ++k) data.J.col(jm.idx_v + k) = data.oMi[i].act_motion(Vector6<S>(jm.S_planar.col(k)));
    } else {
      data.J.col(jm.idx_v) = data.oMi[i].act_motion(jm.S_col);
    }
  }
  return data.J;
}

/// Jacobian of frame `frame` from the data.J and data.oMi of compute_joint_jacobians.
/// J_out must be 6 x nv; columns outside the frame's support are set to zero.
template <typename S, typename M>
void frame_jacobian(const ModelTpl<S>& model, DataTpl<S>& data, int frame, ReferenceFrame ref,
                    const Eigen::MatrixBase<M>& J_out_) {
  auto& J_out = const_cast<Eigen::MatrixBase<M>&>(J_out_);
  detail::check_data(model, data, "frame_jacobian");
  if (frame < 0 || frame >= model.nframes())
    throw ArgumentError("frame_jacobian: frame index " + std::to_string(frame) + " out of range [0, " +
                        std::to_string(model.nframes()) + ")");
  if (J_out.rows() != 6 || J_out.cols() != model.nv)
    throw ArgumentError("frame_jacobian: output must be 6 x " + std::to_string(model.nv));
  const SE3Tpl<S>& oMf = update_frame_placement(model, data, frame);
  J_out.setZero();
  const int joint = model.frames[frame].parent_joint;
  for (int j = joint; j > 0; j = model.parents[j]) {  // the joints that move the frame
    const auto& jm = model.joints[j];
    for (int k = 0; k < jm.nv(); ++k) {
      const int col = jm.idx_v + k;
      const Vector6<S> Jw = data.J.col(col);
      switch (ref) {
        case ReferenceFrame::World: J_out.col(col) = Jw; break;
        case ReferenceFrame::Local: J_out.col(col) = oMf.act_inv_motion(Jw); break;
        case ReferenceFrame::LocalWorldAligned:
          J_out.col(col).template head<3>() =
              Jw.template head<3>() + Jw.template tail<3>().cross(oMf.p);
          J_out.col(col).template tail<3>() = Jw.template tail<3>();
          break;
      }
    }
  }
}

// double versions are compiled in src/ (see config.hpp)
FLEXDYN_EXTERN_TEMPLATE const Matrix6X<double>& compute_joint_jacobians<double>(const Model&, Data&, const VecRefD&);

}  // namespace flexdyn
