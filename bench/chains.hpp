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

}  // namespace flexdyn_bench
