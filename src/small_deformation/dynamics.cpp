// The small-deformation model: building it from a CompliantModel, converting
// its state to and from the exact formulation, and its static deflection
// (see model/small_deformation_model.hpp, algorithm/small_deformation_dynamics.hpp).
#define FLEXDYN_INSTANTIATING
#include "flexdyn/small_deformation/dynamics.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>
#include <sstream>

#include "flexdyn/scalar/dual.hpp"
#include "flexdyn/spatial/so3.hpp"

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

namespace {

Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& t) {
  return so3_right_jacobian_inverse<double>(t).inverse();
}

}  // namespace

void small_to_exact_state(const SmallDeformationModel& sm, const Eigen::VectorXd& x, const Eigen::VectorXd& xd,
                          Eigen::VectorXd& q, Eigen::VectorXd& v) {
  const CompliantModel& cm = sm.compliant;
  detail::check_size<double>(x, sm.nx(), "x", "small_to_exact_state");
  detail::check_size<double>(xd, sm.nx(), "xd", "small_to_exact_state");
  q = Eigen::VectorXd::Zero(cm.nq());
  v = Eigen::VectorXd::Zero(cm.nv());
  for (int i = 1; i <= sm.n(); ++i) {
    const SmallDeformationJoint& J = sm.joints[static_cast<std::size_t>(i)];
    const int k = 7 * (i - 1);
    const Eigen::Vector3d a = cm.rigid.joints[i].axis;
    const Eigen::Vector3d d = J.R_axis * x.segment<3>(k + 1), delta = J.R_axis * x.segment<3>(k + 4);
    const Eigen::Vector3d d_dot = J.R_axis * xd.segment<3>(k + 1), delta_dot = J.R_axis * xd.segment<3>(k + 4);
    const Eigen::Matrix3d R_J = axis_rotation<double>(a, std::cos(x[k]), std::sin(x[k]));
    const Eigen::Matrix3d R_X = so3_exp<double>(delta) * R_J;
    const auto& jl = cm.augmented.joints[cm.link_joint[i]];
    q.segment<3>(jl.idx_q) = d;
    q.segment<4>(jl.idx_q + 3) = Eigen::Quaterniond(R_X).normalized().coeffs();
    v.segment<3>(jl.idx_v) = R_X.transpose() * d_dot;
    v.segment<3>(jl.idx_v + 3) = R_J.transpose() * (right_jacobian(delta) * delta_dot) + a * xd[k];
    if (cm.rotor_joint[i] >= 0) {
      const auto& jr = cm.augmented.joints[cm.rotor_joint[i]];
      q[jr.idx_q] = J.gear_ratio * x[k];
      v[jr.idx_v] = J.gear_ratio * xd[k];
    }
  }
}

void exact_to_small_state(const SmallDeformationModel& sm, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                          Eigen::VectorXd& x, Eigen::VectorXd& xd, const Eigen::VectorXd* ddq, Eigen::VectorXd* xdd) {
  const CompliantModel& cm = sm.compliant;
  detail::check_size<double>(q, cm.nq(), "q", "exact_to_small_state");
  detail::check_size<double>(v, cm.nv(), "v", "exact_to_small_state");
  if (ddq) detail::check_size<double>(*ddq, cm.nv(), "ddq", "exact_to_small_state");
  x = Eigen::VectorXd::Zero(sm.nx());
  xd = Eigen::VectorXd::Zero(sm.nx());
  if (xdd) *xdd = Eigen::VectorXd::Zero(sm.nx());
  for (int i = 1; i <= sm.n(); ++i) {
    const SmallDeformationJoint& J = sm.joints[static_cast<std::size_t>(i)];
    const int k = 7 * (i - 1);
    const Eigen::Vector3d a = cm.rigid.joints[i].axis;
    const auto& jl = cm.augmented.joints[cm.link_joint[i]];
    const SE3 X = joint_transform(jl, SE3(), q);
    const Eigen::Vector3d nu = v.segment<3>(jl.idx_v), w = v.segment<3>(jl.idx_v + 3);
    double qm, qm_dot = 0, qm_dd = 0;
    const bool gear = cm.rotor_joint[i] >= 0;
    if (gear) {
      const auto& jr = cm.augmented.joints[cm.rotor_joint[i]];
      qm = q[jr.idx_q] / J.gear_ratio;
      qm_dot = v[jr.idx_v] / J.gear_ratio;
      if (ddq) qm_dd = (*ddq)[jr.idx_v] / J.gear_ratio;
    } else {
      const Eigen::Quaterniond quat(X.R);
      qm = 2 * std::atan2(a.dot(quat.vec()), quat.w());
    }
    const Eigen::Matrix3d R_J = axis_rotation<double>(a, std::cos(qm), std::sin(qm));
    const Eigen::Vector3d delta = so3_log<double>(Eigen::Matrix3d(X.R * R_J.transpose()));
    const Eigen::Matrix3d Jinv = so3_right_jacobian_inverse<double>(delta);
    if (!gear) qm_dot = a.dot(Jinv * R_J * w) / a.dot(Jinv * a);  // keeps delta perpendicular to a
    const Eigen::Vector3d w_D = R_J * (w - qm_dot * a);
    const Eigen::Vector3d delta_dot = Jinv * w_D;
    x[k] = qm;
    xd[k] = qm_dot;
    x.segment<3>(k + 1) = J.R_axis.transpose() * X.p;
    x.segment<3>(k + 4) = J.R_axis.transpose() * delta;
    xd.segment<3>(k + 1) = J.R_axis.transpose() * (X.R * nu);
    xd.segment<3>(k + 4) = J.R_axis.transpose() * delta_dot;
    if (!xdd || !ddq) continue;
    if (!gear)
      throw ArgumentError("exact_to_small_state: accelerations are converted for gear-driven joints only (" +
                          joint_label(cm, i) + ")");
    const Eigen::Vector3d nu_dot = ddq->segment<3>(jl.idx_v), w_dot = ddq->segment<3>(jl.idx_v + 3);
    // d_dd = R_X (nu_dot + w x nu); delta_dd = d/dt(Jr^-1(delta)) w_D + Jr^-1 w_D_dot
    const Eigen::Vector3d w_D_dot = R_J * (w_dot - qm_dd * a + qm_dot * a.cross(w));
    Vector3<Dual> delta_dual;
    for (int c = 0; c < 3; ++c) delta_dual[c] = Dual(delta[c], delta_dot[c]);
    const Matrix3<Dual> Jd = so3_right_jacobian_inverse<Dual>(delta_dual);
    Eigen::Matrix3d Jinv_dot;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Jinv_dot(r, c) = Jd(r, c).deriv();
    (*xdd)[k] = qm_dd;
    xdd->segment<3>(k + 1) = J.R_axis.transpose() * (X.R * (nu_dot + w.cross(nu)));
    xdd->segment<3>(k + 4) = J.R_axis.transpose() * (Jinv_dot * w_D + Jinv * w_D_dot);
  }
}

SmallStaticDeflectionResult small_static_deflection(const SmallDeformationModel& sm, const Eigen::VectorXd& q_rigid,
                                                    double tolerance, int max_iterations) {
  const CompliantModel& cm = sm.compliant;
  // unknowns: d, delta of gear joints; d, delta_x, delta_y of direct-drive joints (the motor
  // holds q); q, d, delta_x, delta_y of passive joints (they hang free)
  std::vector<int> idx, owner;
  for (int i = 1; i <= sm.n(); ++i) {
    const DriveType drive = sm.joints[static_cast<std::size_t>(i)].drive;
    for (int c = drive == DriveType::Passive ? 0 : 1; c < (drive == DriveType::Gear ? 7 : 6); ++c) {
      idx.push_back(7 * (i - 1) + c);
      owner.push_back(i);
    }
  }
  const int m = static_cast<int>(idx.size());
  SmallStaticDeflectionResult res;
  res.x = sm.undeformed_state(q_rigid);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(sm.nx());
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(sm.n());
  SmallDeformationData data(sm);
  // The Jacobian is taken on the same arm without clearances: inside a backlash gap the axial
  // stiffness is zero and Newton could not move the joint across it (a semi-smooth Newton step
  // uses the slope of the contact branch instead).
  SmallDeformationModel smooth = sm;
  bool clearance = false;
  for (int i = 1; i <= sm.n(); ++i) {
    clearance = clearance || sm.joints[static_cast<std::size_t>(i)].params.backlash > 0;
    smooth.joints[static_cast<std::size_t>(i)].params.backlash = 0.0;
  }
  if (clearance) {
    // start on the right side of every gap: the arm without clearances tells which way each gear
    // spring is loaded; the teeth then rest one clearance further that way
    res.x = small_static_deflection(smooth, q_rigid, tolerance, max_iterations).x;
    for (int i = 1; i <= sm.n(); ++i) {
      const SmallDeformationJoint& J = sm.joints[static_cast<std::size_t>(i)];
      if (J.drive != DriveType::Gear) continue;
      double& dz = res.x[7 * (i - 1) + 6];
      dz += dz >= 0 ? J.params.backlash : -J.params.backlash;
    }
  }
  SmallDeformationDataTpl<Dual> data_dual(sm);
  const VectorX<Dual> zero_dual = VectorX<Dual>::Zero(sm.nx()), qdd_dual = VectorX<Dual>::Zero(sm.n());
  auto residual = [&](const Eigen::VectorXd& x) {
    small_deformation_dynamics<double>(sm, data, x, zero, qdd, SmallDeformationProblem::Inverse);
    Eigen::VectorXd r(m);
    for (int c = 0; c < m; ++c) r[c] = data.xdd[idx[c]];
    return r;
  };
  Eigen::VectorXd r = residual(res.x);
  const double scale = 1.0 + r.cwiseAbs().maxCoeff();
  for (res.iterations = 0;; ++res.iterations) {
    res.residual = m ? r.cwiseAbs().maxCoeff() : 0.0;
    res.residual_history.push_back(res.residual);
    if (res.residual <= tolerance * scale) break;
    if (res.iterations >= max_iterations) {
      Eigen::Index worst = 0;
      r.cwiseAbs().maxCoeff(&worst);
      std::ostringstream os;
      os << "small_static_deflection: Newton iteration did not converge in " << max_iterations
         << " iterations (residual " << res.residual << " at " << joint_label(cm, owner[worst]) << ")";
      throw ConvergenceError(os.str());
    }
    Eigen::MatrixXd Jac(m, m);
    for (int c = 0; c < m; ++c) {
      VectorX<Dual> xs = res.x.cast<Dual>();
      xs[idx[c]] = Dual(res.x[idx[c]], 1.0);
      small_deformation_dynamics<Dual>(smooth, data_dual, xs, zero_dual, qdd_dual, SmallDeformationProblem::Inverse);
      for (int rr = 0; rr < m; ++rr) Jac(rr, c) = data_dual.xdd[idx[rr]].deriv();
    }
    const Eigen::VectorXd step = detail::static_newton_step(Jac, r);
    if (!step.allFinite())
      throw ConvergenceError("small_static_deflection: singular stiffness (the Jacobian could not be inverted)");
    // backtracking: the first step length that reduces the residual; if none does (crossing a
    // backlash gap the residual stays flat), the full step
    double t = 1.0;
    Eigen::VectorXd x_try = res.x, r_try;
    bool reduced = false;
    for (int ls = 0; ls < 20 && !reduced; ++ls, t *= 0.5) {
      x_try = res.x;
      for (int c = 0; c < m; ++c) x_try[idx[c]] += t * step[c];
      r_try = residual(x_try);
      reduced = r_try.cwiseAbs().maxCoeff() < res.residual;
    }
    if (!reduced) {
      x_try = res.x;
      for (int c = 0; c < m; ++c) x_try[idx[c]] += step[c];
      r_try = residual(x_try);
    }
    res.x = x_try;
    r = r_try;
    if (step.cwiseAbs().maxCoeff() < 1e-14) break;  // at the round-off floor of stiff springs
  }
  residual(res.x);
  res.u = data.u;
  return res;
}

}  // namespace flexdyn
