// Static deflection of the exact model by Newton's method with an autodiff Jacobian
// (compliant/static_deflection.hpp), on the shared solver (numerics/newton.hpp).
#include "flexdyn/compliant/static_deflection.hpp"

#include <sstream>

#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/algorithm/rnea.hpp"
#include "flexdyn/compliance/joint_spring.hpp"
#include "flexdyn/model/configuration.hpp"
#include "flexdyn/scalar/dual.hpp"
#include "../numerics/newton.hpp"

namespace flexdyn {

namespace {


/// The static generalized-force balance g - J^T w - tau_spring on all augmented dofs.
template <typename S>
VectorX<S> static_balance(const CompliantModel& cm, const ModelTpl<S>& aug, DataTpl<S>& data,
                          const VectorX<S>& q, const StaticDeflectionOptions& opt) {
  const VectorX<S> zero = VectorX<S>::Zero(aug.nv);
  const AlignedVector<Vector6<S>>* fext_ptr = nullptr;
  AlignedVector<Vector6<S>> fext;
  if (opt.frame >= 0) {
    forward_kinematics(aug, data, q);
    const FrameTpl<S>& fr = aug.frames[opt.frame];
    const SE3Tpl<S> oMf = data.oMi[fr.parent_joint] * fr.placement;
    const SE3Tpl<S>& oMi = data.oMi[fr.parent_joint];
    const Vector3<S> F = opt.wrench.head<3>().cast<S>();
    const Vector3<S> M = opt.wrench.tail<3>().cast<S>() + (oMf.p - oMi.p).cross(F);
    fext.assign(static_cast<std::size_t>(aug.njoints), Vector6<S>::Zero());
    fext[fr.parent_joint].template head<3>() = oMi.R.transpose() * F;
    fext[fr.parent_joint].template tail<3>() = oMi.R.transpose() * M;
    fext_ptr = &fext;
  }
  VectorX<S> r = detail::rnea_impl<S>(aug, data, q, zero, zero, fext_ptr);
  for (int i = 1; i < cm.rigid.njoints; ++i) {
    if (!cm.compliant[i]) continue;
    const auto& jl = aug.joints[cm.link_joint[i]];
    const auto& jrot = aug.joints[cm.rotor_joint[i]];
    const SE3Tpl<S> X = joint_transform(jl, SE3Tpl<S>(), q);
    const Vector3<S> axis = cm.rigid.joints[i].axis.cast<S>();
    const JointSpringResult<S> s =
        cm.rigid.joints[i].type == JointType::Prismatic
            ? prismatic_joint_spring<S>(cm.params[i], axis, X, Vector6<S>::Zero(), q[jrot.idx_q], S(0))
            : gear_joint_spring<S>(cm.params[i], axis, X, Vector6<S>::Zero(), q[jrot.idx_q], S(0));
    r.template segment<6>(jl.idx_v) -= s.tau_link;
    r[jrot.idx_v] -= s.tau_rotor;
  }
  return r;
}

/// q with a Dual tangent along the k-th local direction of the free flyer at idx (q, v indices).
VectorX<Dual> seeded_configuration(const Eigen::VectorXd& q, int iq, int k) {
  VectorX<Dual> qd(q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) qd[i] = Dual(q[i], 0.0);
  const Eigen::Quaterniond quat(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]);
  if (k < 3) {  // p + eps R e_k
    const Eigen::Vector3d dp = quat.toRotationMatrix().col(k);
    for (int c = 0; c < 3; ++c) qd[iq + c] = Dual(q[iq + c], dp[c]);
  } else {      // quat (x) (eps/2 e_k, 1)
    const Eigen::Vector3d e = 0.5 * Eigen::Vector3d::Unit(k - 3);
    const Eigen::Vector3d dv = quat.w() * e + quat.vec().cross(e);
    const double dw = -quat.vec().dot(e);
    for (int c = 0; c < 3; ++c) qd[iq + 3 + c] = Dual(q[iq + 3 + c], dv[c]);
    qd[iq + 6] = Dual(q[iq + 6], dw);
  }
  return qd;
}

}  // namespace

StaticDeflectionOptions::Method static_deflection_method_from_string(const std::string& s) {
  if (s == "newton") return StaticDeflectionOptions::Method::Newton;
  if (s == "fixed_point") return StaticDeflectionOptions::Method::FixedPoint;
  throw ArgumentError("static_deflection: method must be 'newton' or 'fixed_point', got '" + s + "'");
}

StaticDeflectionResult static_deflection(const CompliantModel& cm, const Eigen::VectorXd& q_rigid,
                                         const StaticDeflectionOptions& opt) {
  const Model& aug = cm.augmented;
  for (int i = 1; i < cm.rigid.njoints; ++i)
    if (cm.compliant[i] && cm.rotor_joint[i] < 0)
      throw ModelError("static_deflection: joint '" + cm.rigid.names[i] +
                       "' is a direct-drive or passive compliant joint; static deflection handles gear drive and "
                       "rigid joints only");
  if (opt.frame >= aug.nframes())
    throw ArgumentError("static_deflection: frame index " + std::to_string(opt.frame) + " out of range");
  if (!opt.wrench.allFinite()) throw ArgumentError("static_deflection: the wrench is not finite");
  // the unknowns: the free-flyer velocity indices of the compliant links
  std::vector<int> cols;
  std::vector<int> owner;  // rigid joint of each unknown
  for (int i = 1; i < cm.rigid.njoints; ++i)
    if (cm.compliant[i])
      for (int k = 0; k < 6; ++k) {
        cols.push_back(aug.joints[cm.link_joint[i]].idx_v + k);
        owner.push_back(i);
      }
  const int n = static_cast<int>(cols.size());
  // The Jacobian is taken on the same robot without clearances: inside a backlash gap the axial
  // stiffness is zero, and a loaded joint started there could not leave it (a semi-smooth Newton
  // step uses the slope of the contact branch instead; the small-deformation model does the same).
  std::vector<CompliantJointParams> smooth_params = cm.params;
  for (auto& p : smooth_params) p.backlash = 0.0;
  const CompliantModel smooth(cm.rigid, cm.compliant, smooth_params);
  Data data(aug);
  const ModelTpl<Dual> aug_dual = aug.cast<Dual>();
  DataTpl<Dual> data_dual(aug_dual);
  const bool block_only = opt.method == StaticDeflectionOptions::Method::FixedPoint;
  detail::NewtonSystem sys;
  sys.residual = [&](const Eigen::VectorXd& q) {
    const Eigen::VectorXd full = static_balance<double>(cm, aug, data, q, opt);
    Eigen::VectorXd r(n);
    for (int c = 0; c < n; ++c) r[c] = full[cols[c]];
    return r;
  };
  // dr/dx by forward-mode autodiff, one sweep per unknown (fixed point: the 6x6 diagonal blocks)
  sys.jacobian = [&](const Eigen::VectorXd& q) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
    for (int c = 0; c < n; ++c) {
      const VectorX<Dual> qd = seeded_configuration(q, aug.joints[cm.link_joint[owner[c]]].idx_q, c % 6);
      const VectorX<Dual> rd = static_balance<Dual>(smooth, aug_dual, data_dual, qd, opt);
      for (int rr = 0; rr < n; ++rr)
        if (!block_only || owner[rr] == owner[c]) J(rr, c) = rd[cols[rr]].deriv();
    }
    return J;
  };
  sys.retract = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& s) {
    Eigen::VectorXd dv = Eigen::VectorXd::Zero(aug.nv);
    for (int c = 0; c < n; ++c) dv[cols[c]] = s[c];
    return integrate(aug, q, dv);
  };
  sys.describe = [&](Eigen::Index k) { return "joint '" + cm.rigid.names[owner[k]] + "'"; };
  detail::NewtonSettings set;
  const Eigen::VectorXd q0 = cm.undeformed_configuration(q_rigid);
  set.tolerance = opt.tolerance;
  set.scale = 1.0 + static_balance<double>(cm, aug, data, q0, opt).cwiseAbs().maxCoeff();
  set.max_iterations = opt.max_iterations;
  set.what = std::string("static_deflection: ") + (block_only ? "fixed-point" : "Newton") + " iteration";
  const detail::NewtonResult nr = detail::solve_newton(sys, q0, set);
  StaticDeflectionResult res;
  res.q = nr.x;
  res.iterations = nr.iterations;
  res.residual = nr.residual;
  res.residual_history = nr.residual_history;
  // holding inputs: the rotor (or rigid joint) rows of the balance
  const Eigen::VectorXd full = static_balance<double>(cm, aug, data, res.q, opt);
  res.u = Eigen::VectorXd::Zero(cm.nu());
  for (int i = 1; i < cm.rigid.njoints; ++i) {
    const auto& jr = cm.rigid.joints[i];
    if (cm.compliant[i]) res.u[jr.idx_v] = full[aug.joints[cm.rotor_joint[i]].idx_v];
    else res.u.segment(jr.idx_v, jr.nv()) = full.segment(aug.joints[cm.link_joint[i]].idx_v, jr.nv());
  }
  return res;
}

}  // namespace flexdyn
