// Building the small-deformation model from a CompliantModel (small_deformation/model.hpp).
#include "flexdyn/small_deformation/model.hpp"

#include <Eigen/Geometry>

#include "flexdyn/algorithm/check.hpp"

namespace flexdyn {

namespace {


/// A rotation taking e_z to the axis a: a signed permutation when a is a coordinate axis.
Eigen::Matrix3d axis_frame(const Eigen::Vector3d& a) {
  for (int k = 0; k < 3; ++k) {
    for (double sg : {1.0, -1.0}) {
      if ((a - sg * Eigen::Vector3d::Unit(k)).norm() > 1e-12) continue;
      Eigen::Matrix3d R;
      R.col(2) = sg * Eigen::Vector3d::Unit(k);
      R.col(0) = Eigen::Vector3d::Unit((k + 1) % 3);
      R.col(1) = R.col(2).cross(R.col(0));
      return R;
    }
  }
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), a).toRotationMatrix();
}

std::string joint_label(const CompliantModel& cm, int i) { return "joint '" + cm.rigid.names[i] + "'"; }

}  // namespace

SmallDeformationModel::SmallDeformationModel(const CompliantModel& cm) : compliant(cm) {
  const Model& rm = cm.rigid;
  const int n = rm.njoints - 1;
  joints.resize(static_cast<std::size_t>(n + 1));
  base_acceleration = -rm.gravity.head<3>();
  for (int i = 1; i <= n; ++i) {
    if (!cm.compliant[i])
      throw ModelError("small-deformation model: " + joint_label(cm, i) +
                       " is rigid; the small-deformation formulation needs every joint compliant "
                       "(use the exact formulation, CompliantModel, for mixed robots)");
    SmallDeformationJoint& J = joints[static_cast<std::size_t>(i)];
    const auto& jm = rm.joints[i];
    if (jm.type == JointType::Prismatic)
      throw ModelError("small-deformation model: " + joint_label(cm, i) +
                       " is a compliant prismatic joint; those are supported in the exact formulation only");
    const CompliantJointParams& par = cm.params[i];
    J.parent = rm.parents[i];
    J.drive = par.drive;
    if (par.drive == DriveType::Direct) has_direct_drive = true;
    J.params = par;
    J.R_axis = axis_frame(jm.axis);
    const Eigen::Matrix3d Rp = J.parent == 0 ? Eigen::Matrix3d::Identity() : joints[J.parent].R_axis;
    const SE3& C = rm.placements[i];
    J.R = ConstMat3(Rp.transpose() * C.R * J.R_axis);
    J.p_hat = ConstVec3(J.R_axis.transpose() * C.R.transpose() * C.p);
    // the link, in its axis frame
    const Inertia& I = rm.inertias[i];
    if (!(I.mass > 0))
      throw ModelError("small-deformation model: the link of " + joint_label(cm, i) +
                       " has no mass; every link must be a free body with positive mass");
    J.inv_mass = 1.0 / I.mass;
    J.com = ConstVec3(J.R_axis.transpose() * I.com);
    // springs in the axis frame; no axial spring or damper for direct and passive joints
    Eigen::Matrix3d Kt = J.R_axis.transpose() * par.K_t * J.R_axis, Bt = J.R_axis.transpose() * par.B_t * J.R_axis;
    Eigen::Matrix3d Kr = J.R_axis.transpose() * par.K_r * J.R_axis, Br = J.R_axis.transpose() * par.B_r * J.R_axis;
    J.axial_stiffness = Kr(2, 2);
    J.axial_damping = Br(2, 2);
    if (par.drive != DriveType::Gear) {
      const Eigen::Matrix3d P = Eigen::Vector3d(1, 1, 0).asDiagonal();
      Kr = P * Kr * P;
      Br = P * Br * P;
    }
    J.neg_K_t = ConstMat3(-Kt);
    J.neg_B_t = ConstMat3(-Bt);
    J.neg_K_r = ConstMat3(-Kr);
    J.neg_B_r = ConstMat3(-Br);
    if (par.drive == DriveType::Gear) {
      const Eigen::Vector3d a = jm.axis;
      const Eigen::Matrix3d& Ir = par.rotor_inertia;
      const double Ia = a.dot(Ir * a);
      const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a * a.transpose();
      const double It = 0.5 * (P * Ir * P).trace();
      if ((Ir - (Ia * a * a.transpose() + It * P)).cwiseAbs().maxCoeff() > 1e-9 * (1 + Ir.cwiseAbs().maxCoeff()))
        throw ModelError("small-deformation model: the rotor inertia of " + joint_label(cm, i) +
                         " must be symmetric about the joint axis (same inertia about every perpendicular axis)");
      J.rotor_axis = J.R.col(2);
      J.rotor_Ia = Ia;
      J.inv_rotor_Ia = 1.0 / Ia;
      J.gear_ratio = par.gear_ratio;
      J.inv_gear_ratio = 1.0 / par.gear_ratio;
      J.rotor_Ia_N = Ia * par.gear_ratio;
      J.rotor_damping_N = par.rotor_damping * par.gear_ratio;
    } else {
      J.rotor_axis = J.R.col(2);  // the direct drive's stator reacts about it
    }
  }
  // link inertias with the rotors they carry (massless rotors on the parent's side of a joint)
  std::vector<Eigen::Matrix3d> Ifull(static_cast<std::size_t>(n + 1)), Ifd(static_cast<std::size_t>(n + 1));
  for (int i = 1; i <= n; ++i) {
    const Eigen::Matrix3d& Ra = joints[static_cast<std::size_t>(i)].R_axis;
    Ifull[i] = Ra.transpose() * rm.inertias[i].I_c * Ra;
    Ifd[i] = Ifull[i];
  }
  for (int c = 1; c <= n; ++c) {
    const SmallDeformationJoint& J = joints[static_cast<std::size_t>(c)];
    if (J.drive != DriveType::Gear || J.parent == 0) continue;
    const Eigen::Matrix3d Rpc = J.R.m * J.R_axis.transpose();  // URDF joint frame in the parent's axis frame
    const Eigen::Matrix3d Ir = Rpc * J.params.rotor_inertia * Rpc.transpose();
    const Eigen::Vector3d a = J.R.m.col(2);
    Ifull[J.parent] += Ir;
    Ifd[J.parent] += Ir - J.rotor_Ia * a * a.transpose();
  }
  for (int i = 1; i <= n; ++i) {
    SmallDeformationJoint& J = joints[static_cast<std::size_t>(i)];
    const Eigen::LLT<Eigen::Matrix3d> lfd(Ifd[i]), lid(Ifull[i]);
    if (lfd.info() != Eigen::Success || lid.info() != Eigen::Success)
      throw ModelError("small-deformation model: the rotational inertia of the link of " + joint_label(cm, i) +
                       " (with the rotors it carries, less their spin) is not positive definite");
    J.inertia = ConstMat3(Ifull[i]);
    J.inv_inertia_fd = ConstMat3(lfd.solve(Eigen::Matrix3d::Identity()));
    J.inv_inertia_id = ConstMat3(lid.solve(Eigen::Matrix3d::Identity()));
  }
}

Eigen::VectorXd SmallDeformationModel::undeformed_state(const Eigen::VectorXd& q_rigid) const {
  const Model& rm = compliant.rigid;
  detail::check_size<double>(q_rigid, rm.nq, "q_rigid", "undeformed_state");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nx());
  for (int i = 1; i <= n(); ++i) {
    const auto& jr = rm.joints[i];
    x[7 * (i - 1)] = jr.type == JointType::RevoluteUnbounded ? std::atan2(q_rigid[jr.idx_q + 1], q_rigid[jr.idx_q])
                                                             : q_rigid[jr.idx_q];
  }
  return x;
}

Eigen::VectorXd SmallDeformationModel::undeformed_rate(const Eigen::VectorXd& v_rigid) const {
  detail::check_size<double>(v_rigid, compliant.rigid.nv, "v_rigid", "undeformed_rate");
  Eigen::VectorXd xd = Eigen::VectorXd::Zero(nx());
  for (int i = 1; i <= n(); ++i) xd[7 * (i - 1)] = v_rigid[compliant.rigid.joints[i].idx_v];
  return xd;
}

}  // namespace flexdyn
