// Joint compliance of a DH robot (calibration/dh_compliance.hpp): the engine's compliant model
// and its exact deflected tool pose.
#include "flexdyn/calibration/dh_compliance.hpp"

#include <cmath>

#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/compliant/static_deflection.hpp"
#include "flexdyn/exception.hpp"

namespace flexdyn {

DhCompliance::DhCompliance(std::vector<Inertia> inertias_, int njoints, double axial, double tilt)
    : inertias(std::move(inertias_)),
      axial_stiffness(Eigen::VectorXd::Constant(njoints, axial)),
      tilt_stiffness(Eigen::VectorXd::Constant(njoints, tilt)) {}

void DhCompliance::check(const DhRobot& robot, const std::string& where) const {
  const int nj = robot.njoints();
  for (const auto& [name, k] : {std::pair<const char*, const Eigen::VectorXd*>{"axial_stiffness", &axial_stiffness},
                                std::pair<const char*, const Eigen::VectorXd*>{"tilt_stiffness", &tilt_stiffness}})
    if (k->size() != nj)
      throw ArgumentError(where + ": " + name + " has " + std::to_string(k->size()) + " entries, the robot " +
                          std::to_string(nj) + " joints (one each)");
  if (static_cast<int>(inertias.size()) != robot.nrows())
    throw ArgumentError(where + ": the compliance needs one inertia per row (" + std::to_string(robot.nrows()) +
                        "), got " + std::to_string(inertias.size()));
  for (int j = 0; j < nj; ++j)
    for (const auto& [name, k] : {std::pair<const char*, double>{"axial", axial_stiffness[j]},
                                  std::pair<const char*, double>{"tilt", tilt_stiffness[j]}})
      if (!(k > 0) || !std::isfinite(k))
        throw ArgumentError(where + ": the " + name + " stiffness of joint " + std::to_string(j + 1) +
                            " must be finite and > 0 (N m/rad), got " + std::to_string(k));
  if (!(translational_stiffness > 0) || !std::isfinite(translational_stiffness))
    throw ArgumentError(where + ": translational stiffness must be finite and > 0 (N/m), got " +
                        std::to_string(translational_stiffness));
  if (!gravity.allFinite()) throw ArgumentError(where + ": gravity is not finite");
}

CompliantModel to_compliant_model(const DhRobot& robot, const DhCompliance& c) {
  c.check(robot, "to_compliant_model");
  Model rigid = robot.to_model(c.inertias, c.payload);
  rigid.gravity.head<3>() = c.gravity;
  const int nj = robot.njoints();
  std::vector<bool> compliant(static_cast<std::size_t>(nj + 1), true);
  compliant[0] = false;
  std::vector<CompliantJointParams> params(static_cast<std::size_t>(nj + 1));
  for (int j = 0; j < nj; ++j) {
    CompliantJointParams& p = params[static_cast<std::size_t>(j + 1)];
    p.K_t = c.translational_stiffness * Eigen::Matrix3d::Identity();
    p.K_r = Eigen::Vector3d(c.tilt_stiffness[j], c.tilt_stiffness[j], c.axial_stiffness[j]).asDiagonal();
    p.drive = DriveType::Gear;
    p.gear_ratio = c.gear_ratio;
    p.rotor_inertia = c.rotor_inertia * Eigen::Matrix3d::Identity();
  }
  return CompliantModel(rigid, compliant, params);
}

SE3 deflected_pose(const CompliantModel& model, const Eigen::VectorXd& q) {
  const StaticDeflectionResult eq = static_deflection(model, q);
  Data data(model.augmented);
  forward_kinematics(model.augmented, data, eq.q);
  return update_frame_placement(model.augmented, data, model.augmented.frame_id("tool"));
}

SE3 deflected_pose(const DhRobot& robot, const DhCompliance& compliance, const Eigen::VectorXd& q) {
  if (q.size() != robot.njoints())
    throw ArgumentError("deflected_pose: q has size " + std::to_string(q.size()) + ", the robot has " +
                        std::to_string(robot.njoints()) + " joints");
  return deflected_pose(to_compliant_model(robot, compliance), q);
}

}  // namespace flexdyn
