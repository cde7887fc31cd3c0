// Lever arms of a robot's tool (tool_levers.hpp).
#include "tool_levers.hpp"

#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/exception.hpp"

namespace flexdyn {
namespace detail {

std::string tool_frame_of(const CompliantModel& cm, const std::string& frame) {
  const auto& frames = cm.rigid.frames;
  if (!frame.empty()) {
    for (const auto& f : frames)
      if (f.name == frame) return frame;
    throw ArgumentError("tool_frame: the robot has no frame named '" + frame + "'");
  }
  for (const auto& f : frames)
    if (f.name == "tool" && f.type == FrameType::Body) return f.name;
  for (auto f = frames.rbegin(); f != frames.rend(); ++f)
    if (f->type == FrameType::Body && f->parent_joint > 0) return f->name;
  throw ArgumentError("tool_tolerance: the robot has no link to put a tool on");
}

Eigen::Vector3d tool_position(const CompliantModel& cm, const Eigen::VectorXd& q, const std::string& frame) {
  const int f = cm.augmented.frame_id(frame, FrameType::Body);
  Data d(cm.augmented);
  forward_kinematics(cm.augmented, d, q);
  const auto& fr = cm.augmented.frames[f];
  const SE3& X = d.oMi[fr.parent_joint];
  return X.p + X.R * fr.placement.p;
}

Eigen::VectorXd position_levers(const std::function<Eigen::Vector3d(const Eigen::VectorXd&)>& p,
                                const Eigen::VectorXd& x) {
  Eigen::VectorXd lever(x.size()), xp = x;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double h = 1e-6 * (1 + std::abs(x[k]));
    xp[k] = x[k] + h;
    const Eigen::Vector3d a = p(xp);
    xp[k] = x[k] - h;
    const Eigen::Vector3d b = p(xp);
    xp[k] = x[k];
    lever[k] = (a - b).norm() / (2 * h);
  }
  return lever;
}

}  // namespace detail
}  // namespace flexdyn
