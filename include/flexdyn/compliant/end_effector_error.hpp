// End-effector error (SPEC §1.3): the actual pose of a frame of the compliant
// robot versus the pose its joint-angle sensors report. The sensors read the
// motor-side angles q_motor = theta / N (rigid joints: their own angle) and know
// nothing of the deformations, so the reported pose is the rigid model's forward
// kinematics at q_motor: e = h - h_hat.
#pragma once
#include <string>

#include "flexdyn/compliant/model.hpp"

namespace flexdyn {

struct EndEffectorError {
  SE3 actual;                  ///< world placement of the frame, deformations included
  SE3 sensed;                  ///< world placement reported by the joint-angle sensors
  Eigen::Vector3d position;    ///< actual.p - sensed.p (m, world axes)
  Eigen::Vector3d orientation; ///< log(actual.R sensed.R^T) (rad, world axes)
};

/// Motor-side joint angles read by the sensors (a rigid-model configuration).
Eigen::VectorXd sensed_configuration(const CompliantModel& cm, const Eigen::VectorXd& q);

EndEffectorError end_effector_error(const CompliantModel& cm, const Eigen::VectorXd& q, const std::string& frame);

}  // namespace flexdyn
