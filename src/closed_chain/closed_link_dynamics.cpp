// The double instantiation of the compliant closed-link dynamics (seed ch. 9).
#define FLEXDYN_INSTANTIATING
#include "flexdyn/closed_chain/closed_link_dynamics.hpp"

namespace flexdyn {

Eigen::VectorXd closed_link_joint_angles(const ClosedLinkModel& m, ClosedLinkData& work, const Eigen::VectorXd& q) {
  const ClosedLinkState x = closed_link_state(m, q, Eigen::VectorXd::Zero(m.nv()), "closed_link_joint_angles");
  return closed_link_dynamics<double>(m, work, x, Eigen::VectorXd::Zero(m.ninputs)).joint_angle;
}

SE3 closed_link_frame_placement(const ClosedLinkModel& m, const ClosedLinkState& x, int frame) {
  if (frame < 0 || frame >= static_cast<int>(m.frames.size()))
    throw ArgumentError("closed_link_frame_placement: frame index " + std::to_string(frame) + " out of range");
  const ClosedLinkFrame& f = m.frames[static_cast<std::size_t>(frame)];
  if (f.link == 0) return f.placement;
  return SE3(x.R[f.link], x.r[f.link]) * f.placement;
}

}  // namespace flexdyn
