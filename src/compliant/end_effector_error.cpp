// Actual versus sensed end-effector pose (see compliant/end_effector_error.hpp).
#include "flexdyn/compliant/end_effector_error.hpp"

#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/spatial/so3.hpp"

namespace flexdyn {

Eigen::VectorXd sensed_configuration(const CompliantModel& cm, const Eigen::VectorXd& q) {
  detail::check_size<double>(q, cm.augmented.nq, "q", "sensed_configuration");
  Eigen::VectorXd qs(cm.rigid.nq);
  for (int i = 1; i < cm.rigid.njoints; ++i) {
    const auto& jr = cm.rigid.joints[i];
    if (!cm.compliant[i]) {
      qs.segment(jr.idx_q, jr.nq()) = q.segment(cm.augmented.joints[cm.link_joint[i]].idx_q, jr.nq());
      continue;
    }
    double angle;
    if (cm.rotor_joint[i] >= 0) {
      angle = q[cm.augmented.joints[cm.rotor_joint[i]].idx_q] / cm.params[i].gear_ratio;
    } else {  // a direct-drive encoder reads the link's twist about the axis
      const SE3 X = joint_transform(cm.augmented.joints[cm.link_joint[i]], SE3(), q);
      const Eigen::Quaterniond quat(X.R);
      angle = 2 * std::atan2(jr.axis.dot(quat.vec()), quat.w());
    }
    if (jr.type == JointType::RevoluteUnbounded) {
      qs[jr.idx_q] = std::cos(angle);
      qs[jr.idx_q + 1] = std::sin(angle);
    } else {
      qs[jr.idx_q] = angle;
    }
  }
  return qs;
}

EndEffectorError end_effector_error(const CompliantModel& cm, const Eigen::VectorXd& q, const std::string& frame) {
  const int fa = cm.augmented.frame_id(frame, FrameType::Body);
  const int fr = cm.rigid.frame_id(frame, FrameType::Body);
  Data da(cm.augmented), dr(cm.rigid);
  forward_kinematics(cm.augmented, da, q);
  forward_kinematics(cm.rigid, dr, sensed_configuration(cm, q));
  EndEffectorError e;
  e.actual = update_frame_placement(cm.augmented, da, fa);
  e.sensed = update_frame_placement(cm.rigid, dr, fr);
  e.position = e.actual.p - e.sensed.p;
  e.orientation = so3_log<double>(Matrix3<double>(e.actual.R * e.sensed.R.transpose()));
  return e;
}

}  // namespace flexdyn
