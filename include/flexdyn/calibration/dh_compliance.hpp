// Joint compliance of a DH robot for calibration (issue 18; SPEC §5, seed 004 §3.3.4 and Table
// 4.6): every joint is a gear-driven compliant joint of the engine (SPEC §1.3) whose rotational
// spring is  K_r = diag(k_tilt, k_tilt, k_axis)  in the joint frame (z: the joint axis) and whose
// bearing is stiff in translation (k_trans). Under gravity and a payload the links sag; the tool
// pose the robot reaches at motor angles q is
//   exact:        the engine's static deflection of the compliant model (compliant/static_deflection.hpp)
//   linear springs:  T = base prod_i [ pre_i Exp(delta_i) Rz(q_i) post_i ] tool,
//                    delta_i = C_i tau_i,  C_i = diag(1/k_tilt, 1/k_tilt, 1/k_axis),
// where tau_i is the moment of gravity on everything beyond joint i about the joint's origin, in
// the joint frame, taken at the pose the previous pass deflected (first pass: undeformed). It
// neglects the bearings' translation and the difference between the moment and the spring's
// rotation-vector torque, both O(delta^2). It is templated on the scalar, so the autodiff scalar
// differentiates it with respect to every geometric parameter and every compliance 1/k:
// calibrate's Jacobian when stiffness is identified.
#pragma once
#include <vector>

#include "flexdyn/calibration/dh_robot.hpp"
#include "flexdyn/compliant/model.hpp"

namespace flexdyn {

struct DhCompliance {
  std::vector<Inertia> inertias;   ///< one per row, in the row's DH frame (DhRobot::to_model)
  Inertia payload;                 ///< at the tool frame (mass 0: none)
  Eigen::VectorXd axial_stiffness; ///< N m/rad about each joint's axis (size njoints)
  Eigen::VectorXd tilt_stiffness;  ///< N m/rad about the two axes across it (size njoints)
  double translational_stiffness = 1e9;  ///< N/m of every bearing (exact model only)
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);  ///< m/s^2, world axes
  double gear_ratio = 100;         ///< of every drive (the static pose does not depend on it)
  double rotor_inertia = 1e-6;     ///< kg m^2 (idem; the engine needs a positive one)

  DhCompliance() = default;
  /// Every joint with the same stiffness; inertias one per row.
  DhCompliance(std::vector<Inertia> inertias_, int njoints, double axial, double tilt);

  /// ArgumentError naming the entry: sizes against the robot, stiffness finite and > 0, masses >= 0.
  void check(const DhRobot& robot, const std::string& where) const;
};

/// The engine's compliant model of the robot (joints "joint1".. as DhRobot::to_model).
CompliantModel to_compliant_model(const DhRobot& robot, const DhCompliance& compliance);

/// The tool pose at motor angles q: the exact static deflection under gravity and the payload.
SE3 deflected_pose(const CompliantModel& model, const Eigen::VectorXd& q);
SE3 deflected_pose(const DhRobot& robot, const DhCompliance& compliance, const Eigen::VectorXd& q);

/// The deflected pose at parameters p (DhRobot::parameters) and compliances c (size 2 njoints:
/// 1/k_axis of every joint, then 1/k_tilt of every joint; rad/(N m)): delta_i = C_i tau_i, with the
/// moments tau_i taken at the pose deflected by the previous pass (passes = 1: the first-order
/// model, moments at the undeformed pose; each pass gains a factor of about |delta| in accuracy).
template <typename S>
SE3Tpl<S> dh_deflected_pose(const DhRobot& r, const DhCompliance& cm, const VectorX<S>& p, const VectorX<S>& c,
                            const VectorX<S>& q, int passes = 3) {
  const int n = r.nrows(), nj = r.njoints();
  const int base_at = DhRobot::kRowParameters * n, tool_at = base_at + DhRobot::kFrameParameters;
  const SE3Tpl<S> base = detail::frame_from_parameters<S>(p, base_at), tool = detail::frame_from_parameters<S>(p, tool_at);
  std::vector<SE3Tpl<S>> pre(static_cast<std::size_t>(n)), post(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) dh_row_factors<S>(r.convention, p, i, pre[static_cast<std::size_t>(i)], post[static_cast<std::size_t>(i)]);
  std::vector<Vector3<S>> delta(static_cast<std::size_t>(nj), Vector3<S>::Zero());
  std::vector<SE3Tpl<S>> joint_frame(static_cast<std::size_t>(nj)), row_frame(static_cast<std::size_t>(n));
  std::vector<int> joint_of_row(static_cast<std::size_t>(n));
  // the chain deflected by delta: every joint frame (after pre, before the deformation) and row frame
  auto chain = [&]() {
    SE3Tpl<S> T = base;
    for (int i = 0, j = 0; i < n; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      if (r.rows[ii].fixed) {
        T = T * pre[ii] * post[ii];
      } else {
        const std::size_t jj = static_cast<std::size_t>(j);
        joint_frame[jj] = T * pre[ii];
        T = joint_frame[jj] * SE3Tpl<S>(so3_exp<S>(delta[jj]), Vector3<S>::Zero()) * detail::rotation_about<S>(2, q[j]) *
            post[ii];
        ++j;
      }
      joint_of_row[ii] = j - 1;  // the joint that carries row i's body
      row_frame[ii] = T;
    }
    return T * tool;
  };
  const Vector3<S> g = cm.gravity.cast<S>();
  SE3Tpl<S> tool_pose = chain();
  for (int pass = 0; pass < passes; ++pass) {
    // gravity moments about every joint's origin, from the bodies it carries
    std::vector<Vector3<S>> moment(static_cast<std::size_t>(nj), Vector3<S>::Zero());
    auto load = [&](const Inertia& body, const SE3Tpl<S>& frame, int carried_by) {
      if (body.mass <= 0) return;
      const Vector3<S> com = frame.R * body.com.cast<S>() + frame.p;
      const Vector3<S> weight = S(body.mass) * g;
      for (int j = 0; j <= carried_by; ++j)
        moment[static_cast<std::size_t>(j)] += (com - joint_frame[static_cast<std::size_t>(j)].p).cross(weight);
    };
    for (int i = 0; i < n && !cm.inertias.empty(); ++i)
      load(cm.inertias[static_cast<std::size_t>(i)], row_frame[static_cast<std::size_t>(i)],
           joint_of_row[static_cast<std::size_t>(i)]);
    load(cm.payload, tool_pose, nj - 1);
    for (int j = 0; j < nj; ++j) {
      const std::size_t jj = static_cast<std::size_t>(j);
      const Vector3<S> tau = joint_frame[jj].R.transpose() * moment[jj];
      delta[jj] = Vector3<S>(c[nj + j] * tau.x(), c[nj + j] * tau.y(), c[j] * tau.z());
    }
    tool_pose = chain();
  }
  return tool_pose;
}

}  // namespace flexdyn
