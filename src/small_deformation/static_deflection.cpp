// Static deflection of the small-deformation model (small_deformation/static_deflection.hpp).
#include "flexdyn/small_deformation/static_deflection.hpp"

#include "flexdyn/scalar/dual.hpp"
#include "flexdyn/small_deformation/dynamics.hpp"
#include "../numerics/newton.hpp"

namespace flexdyn {

StaticDeflectionResult static_deflection(const SmallDeformationModel& sm, const Eigen::VectorXd& q_rigid,
                                         const StaticDeflectionOptions& opt) {
  const CompliantModel& cm = sm.compliant;
  if (opt.frame >= 0)
    throw ArgumentError("static_deflection: the small-deformation model takes no external wrench (frame " +
                        std::to_string(opt.frame) + "); use the exact model (CompliantModel)");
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
  Eigen::VectorXd x0 = sm.undeformed_state(q_rigid);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(sm.nx());
  const Eigen::VectorXd qdd = Eigen::VectorXd::Zero(sm.n());
  SmallDeformationData data(sm);
  // The Jacobian is taken on the same arm without clearances: inside a backlash gap the axial
  // stiffness is zero and Newton could not move the joint across it (a semi-smooth Newton step
  // uses the slope of the contact branch instead).
  SmallDeformationModel smooth = sm;
  bool clearance = false;
  std::vector<double> smooth_dz(static_cast<std::size_t>(sm.n() + 1), 0.0);  // the gear springs without clearances
  for (int i = 1; i <= sm.n(); ++i) {
    clearance = clearance || sm.joints[static_cast<std::size_t>(i)].params.backlash > 0;
    smooth.joints[static_cast<std::size_t>(i)].params.backlash = 0.0;
  }
  if (clearance) {
    // start on the right side of every gap: the arm without clearances tells which way each gear
    // spring is loaded; the teeth then rest one clearance further that way
    x0 = static_deflection(smooth, q_rigid, opt).q;
    for (int i = 1; i <= sm.n(); ++i) {
      const SmallDeformationJoint& J = sm.joints[static_cast<std::size_t>(i)];
      if (J.drive != DriveType::Gear) continue;
      double& dz = x0[7 * (i - 1) + 6];
      smooth_dz[static_cast<std::size_t>(i)] = dz;
      dz += dz >= 0 ? J.params.backlash : -J.params.backlash;
    }
  }
  SmallDeformationDataTpl<Dual> data_dual(sm);
  const VectorX<Dual> zero_dual = VectorX<Dual>::Zero(sm.nx()), qdd_dual = VectorX<Dual>::Zero(sm.n());
  const bool block_only = opt.method == StaticDeflectionOptions::Method::FixedPoint;
  detail::NewtonSystem sys;
  sys.residual = [&](const Eigen::VectorXd& x) {
    small_deformation_dynamics<double>(sm, data, x, zero, qdd, SmallDeformationProblem::Inverse);
    Eigen::VectorXd r(m);
    for (int c = 0; c < m; ++c) r[c] = data.xdd[idx[c]];
    return r;
  };
  // dr/dx by forward-mode autodiff, one sweep per unknown (fixed point: each joint's own block)
  sys.jacobian = [&](const Eigen::VectorXd& x) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, m);
    for (int c = 0; c < m; ++c) {
      VectorX<Dual> xs = x.cast<Dual>();
      xs[idx[c]] = Dual(x[idx[c]], 1.0);
      small_deformation_dynamics<Dual>(smooth, data_dual, xs, zero_dual, qdd_dual, SmallDeformationProblem::Inverse);
      for (int rr = 0; rr < m; ++rr)
        if (!block_only || owner[rr] == owner[c]) J(rr, c) = data_dual.xdd[idx[rr]].deriv();
    }
    return J;
  };
  sys.retract = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& s) {
    Eigen::VectorXd y = x;
    for (int c = 0; c < m; ++c) y[idx[c]] += s[c];
    return y;
  };
  sys.describe = [&](Eigen::Index k) { return "joint '" + cm.rigid.names[owner[k]] + "'"; };
  detail::NewtonSettings set;
  set.tolerance = opt.tolerance;
  set.scale = 1.0 + sys.residual(x0).cwiseAbs().maxCoeff();
  set.max_iterations = opt.max_iterations;
  set.what = std::string("static_deflection (small-deformation model): ") + (block_only ? "fixed-point" : "Newton") +
             " iteration";
  set.throw_on_failure = !clearance;
  detail::NewtonResult nr = detail::solve_newton(sys, x0, set);
  // A joint whose load is nearly zero in the arm without clearances (a wrist roll, a vertical
  // axis) may rest against the other tooth flank: inside its gap the residual is flat, and Newton
  // cannot cross it. Each such joint is started once on the other side.
  std::vector<bool> flipped(static_cast<std::size_t>(sm.n() + 1), false);
  while (!nr.converged) {
    const int i = owner[static_cast<std::size_t>(nr.worst)];
    const SmallDeformationJoint& J = sm.joints[static_cast<std::size_t>(i)];
    if (J.drive != DriveType::Gear || !(J.params.backlash > 0) || flipped[static_cast<std::size_t>(i)])
      throw ConvergenceError(nr.failure);
    flipped[static_cast<std::size_t>(i)] = true;
    double& dz = x0[7 * (i - 1) + 6];
    dz += dz >= smooth_dz[static_cast<std::size_t>(i)] ? -2 * J.params.backlash : 2 * J.params.backlash;
    nr = detail::solve_newton(sys, x0, set);
  }
  StaticDeflectionResult res;
  res.q = nr.x;
  res.iterations = nr.iterations;
  res.residual = nr.residual;
  res.residual_history = nr.residual_history;
  sys.residual(res.q);
  res.u = data.u;
  return res;
}

}  // namespace flexdyn
