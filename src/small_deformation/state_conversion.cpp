// Small-deformation state <-> exact state (small_deformation/state_conversion.hpp).
#include "flexdyn/small_deformation/state_conversion.hpp"

#include <Eigen/Geometry>

#include "flexdyn/algorithm/check.hpp"
#include "flexdyn/compliant/joint_twist.hpp"
#include "flexdyn/scalar/dual.hpp"
#include "flexdyn/spatial/so3.hpp"

namespace flexdyn {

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
      qm = free_twist_angle<double>(a, quat.vec(), quat.w());
    }
    const Eigen::Matrix3d R_J = axis_rotation<double>(a, std::cos(qm), std::sin(qm));
    const Eigen::Vector3d delta = so3_log<double>(Eigen::Matrix3d(X.R * R_J.transpose()));
    const Eigen::Matrix3d Jinv = so3_right_jacobian_inverse<double>(delta);
    if (!gear) qm_dot = free_twist_rate<double>(a, R_J, Jinv, w);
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
      throw ArgumentError("exact_to_small_state: accelerations are converted for gear-driven joints only (joint '" +
                          cm.rigid.names[i] + "')");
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

}  // namespace flexdyn
