// Serial chains shared by the bench binaries: revolute joints with axes
// alternating z and y, links 0.3 m along x, and their compliant versions.
#pragma once
#include <flexdyn/flexdyn.hpp>

#include <string>
#include <vector>

namespace flexdyn_bench {

inline flexdyn::Model serial_chain(int n) {
  using namespace flexdyn;
  Model m;
  for (int i = 1; i <= n; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(i % 2 ? 2 : 1);
    const SE3 X(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i == 1 ? 0.0 : 0.3, 0, 0));
    const int id = m.add_joint(i - 1, JointModelTpl<double>::make(JointType::Revolute, axis), X, "j" + std::to_string(i));
    m.append_body(id, Inertia(1.0, Eigen::Vector3d(0.15, 0, 0), Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal()));
  }
  return m;
}

/// Every joint compliant (stiffness of the order of the seed's arm), gear or direct drive.
inline flexdyn::CompliantModel compliant_serial_chain(int n, flexdyn::DriveType drive = flexdyn::DriveType::Gear) {
  using namespace flexdyn;
  CompliantJointParams p = CompliantJointParams::isotropic(1e7, 1e3, 1e5, 1e2);
  p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
  p.gear_ratio = 60;
  p.drive = drive;
  return CompliantModel(serial_chain(n), std::vector<bool>(n + 1, true), std::vector<CompliantJointParams>(n + 1, p));
}

/// The same chain with general geometry: every placement rotated, axes and inertias in general
/// position (no structural zeros or ones for the sparse constants to skip).
inline flexdyn::CompliantModel general_compliant_serial_chain(int n, flexdyn::DriveType drive = flexdyn::DriveType::Gear) {
  using namespace flexdyn;
  Model m;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  const Eigen::Matrix3d I = R * Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal() * R.transpose();
  for (int i = 1; i <= n; ++i) {
    const int id = m.add_joint(i - 1, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d(1, 2, 3).normalized()),
                               SE3(R, Eigen::Vector3d(0.3, 0.05, 0.02)), "j" + std::to_string(i));
    m.append_body(id, Inertia(1.0, Eigen::Vector3d(0.15, 0.01, 0.02), I));
  }
  CompliantJointParams p = CompliantJointParams::isotropic(1e7, 1e3, 1e5, 1e2);
  p.K_r = R * Eigen::Vector3d(1e5, 2e5, 3e5).asDiagonal() * R.transpose();
  p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
  p.gear_ratio = 60;
  p.drive = drive;
  return CompliantModel(m, std::vector<bool>(n + 1, true), std::vector<CompliantJointParams>(n + 1, p));
}

/// The serial chain as a closed-link graph (seed ch. 9 model: links are free bodies), every joint
/// gear-driven with the seed's PD gains, links 0.3 m along x, axes alternating z and y.
inline flexdyn::ClosedLinkModel closed_link_chain(int n) {
  using namespace flexdyn;
  ClosedLinkModel m;
  m.name = "closed_link_chain";
  CompliantJointParams p = CompliantJointParams::isotropic(1e7, 1e3, 1e5, 1e2);
  p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
  p.gear_ratio = 50;
  p.kp = 50;
  p.kv = 2;
  for (int i = 1; i <= n; ++i) {
    m.add_link("l" + std::to_string(i), 1.0, Eigen::Vector3d(0.15, 0, 0),
               Eigen::Vector3d(0.01, 0.02, 0.025).asDiagonal().toDenseMatrix());
    const SE3 at(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i == 1 ? 0.0 : 0.3, 0, 0));
    m.add_joint("j" + std::to_string(i), i - 1, i, at, SE3(), p, Eigen::Vector3d::Unit(i % 2 ? 2 : 1));
  }
  return m;
}

}  // namespace flexdyn_bench
