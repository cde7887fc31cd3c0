#include "flexdyn/analysis/linearization.hpp"

#include <functional>
#include <string>

#include "flexdyn/algorithm/derivatives.hpp"
#include "flexdyn/compliant/dynamics.hpp"
#include "flexdyn/model/configuration.hpp"
#include "flexdyn/exception.hpp"
#include "flexdyn/scalar/dual.hpp"
#include "flexdyn/small_deformation/data.hpp"
#include "flexdyn/small_deformation/dynamics.hpp"

namespace flexdyn {

namespace {

void check_size(const Eigen::VectorXd& x, Eigen::Index n, const char* name, const char* fn) {
  if (x.size() != n || !x.allFinite())
    throw ArgumentError(std::string(fn) + ": " + name + " must be finite and of size " + std::to_string(n) + ", got size " +
                        std::to_string(x.size()));
}

/// A and B of y' = (v, a(q, v, u)) from `accel(q, v, u)` on dual numbers, one sweep per column of
/// (q, v, u); nq = nv here (the small-deformation model: no derivative routine of its own).
LinearSystem sweep(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& u,
                   const std::function<VectorX<Dual>(const VectorX<Dual>&, const VectorX<Dual>&, const VectorX<Dual>&)>& accel) {
  const Eigen::Index n = q.size(), nu = u.size();
  LinearSystem s;
  s.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  s.B = Eigen::MatrixXd::Zero(2 * n, nu);
  s.A.topRightCorner(n, n).setIdentity();  // q' = v
  VectorX<Dual> qd(n), vd(n), ud(nu);
  for (Eigen::Index col = 0; col < 2 * n + nu; ++col) {
    for (Eigen::Index k = 0; k < n; ++k) qd[k] = Dual(q[k], k == col ? 1.0 : 0.0);
    for (Eigen::Index k = 0; k < n; ++k) vd[k] = Dual(v[k], n + k == col ? 1.0 : 0.0);
    for (Eigen::Index k = 0; k < nu; ++k) ud[k] = Dual(u[k], 2 * n + k == col ? 1.0 : 0.0);
    const VectorX<Dual> a = accel(qd, vd, ud);
    for (Eigen::Index r = 0; r < n; ++r) {
      if (col < 2 * n) s.A(n + r, col) = a[r].deriv();
      else s.B(n + r, col - 2 * n) = a[r].deriv();
    }
  }
  s.C = Eigen::MatrixXd::Identity(2 * n, 2 * n);
  s.D = Eigen::MatrixXd::Zero(2 * n, nu);
  return s;
}

}  // namespace

LinearSystem linearize(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& tau) {
  const char* fn = "linearize";
  for (int i = 1; i < model.njoints; ++i) {
    const JointType t = model.joints[static_cast<std::size_t>(i)].type;
    if (t != JointType::Revolute && t != JointType::Prismatic)
      throw ArgumentError(std::string(fn) + ": joint '" + model.names[static_cast<std::size_t>(i)] +
                          "' is not revolute or prismatic: its coordinates are not a vector space (linearize the "
                          "revolute and prismatic trees)");
  }
  check_size(q, model.nq, "q", fn);
  check_size(v, model.nv, "v", fn);
  check_size(tau, model.nv, "tau", fn);
  // the rigid robot's ABA derivatives exist already (algorithm/derivatives.hpp, forward mode)
  AutodiffWorkspace ws(model);
  const AbaDerivatives d = aba_derivatives(ws, q, v, tau);
  const Eigen::Index n = model.nv;
  LinearSystem s;
  s.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  s.A.topRightCorner(n, n).setIdentity();  // q' = v
  s.A.bottomLeftCorner(n, n) = d.dddq_dq;
  s.A.bottomRightCorner(n, n) = d.dddq_dv;
  s.B = Eigen::MatrixXd::Zero(2 * n, n);
  s.B.bottomRows(n) = d.dddq_dtau;
  s.C = Eigen::MatrixXd::Identity(2 * n, 2 * n);
  s.D = Eigen::MatrixXd::Zero(2 * n, n);
  return s;
}

LinearSystem linearize(const SmallDeformationModel& sm, const Eigen::VectorXd& x, const Eigen::VectorXd& xd,
                       const Eigen::VectorXd& u) {
  const char* fn = "linearize";
  check_size(x, sm.nx(), "x", fn);
  check_size(xd, sm.nx(), "xd", fn);
  check_size(u, sm.nu(), "u", fn);
  SmallDeformationDataTpl<Dual> dd(sm);
  return sweep(x, xd, u, [&](const VectorX<Dual>& xq, const VectorX<Dual>& xv, const VectorX<Dual>& ud) {
    return VectorX<Dual>(small_deformation_forward_dynamics<Dual>(sm, dd, xq, xv, ud));
  });
}

LinearSystem linearize(const CompliantModel& cm, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                       const Eigen::VectorXd& u) {
  const char* fn = "linearize";
  const Model& aug = cm.augmented;
  for (int i = 1; i < aug.njoints; ++i)
    if (aug.joints[static_cast<std::size_t>(i)].type == JointType::Planar)
      throw ArgumentError(std::string(fn) + ": joint '" + aug.names[static_cast<std::size_t>(i)] +
                          "' is planar: its tangent-space linearisation is not implemented");
  check_size(q, aug.nq, "q", fn);
  check_size(v, aug.nv, "v", fn);
  check_size(u, cm.nu(), "u", fn);
  check_configuration(aug, q, fn);
  const int n = aug.nv, nu = cm.nu();
  LinearSystem s;
  s.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  s.B = Eigen::MatrixXd::Zero(2 * n, nu);
  s.A.topRightCorner(n, n).setIdentity();
  // the chart q = integrate(q0, xi): xi' = Jr(xi)^-1 v, whose slope at xi = 0 is -1/2 ad_v for a
  // free flyer's SE(3) block (v = (nu, w) local): -1/2 [[w^, nu^], [0, w^]]; 0 for the other joints
  for (int i = 1; i < aug.njoints; ++i) {
    const auto& jm = aug.joints[static_cast<std::size_t>(i)];
    if (jm.type != JointType::FreeFlyer) continue;
    const Eigen::Vector3d nu_v = v.segment<3>(jm.idx_v), w = v.segment<3>(jm.idx_v + 3);
    s.A.block<3, 3>(jm.idx_v, jm.idx_v) = -0.5 * skew<double>(w);
    s.A.block<3, 3>(jm.idx_v, jm.idx_v + 3) = -0.5 * skew<double>(nu_v);
    s.A.block<3, 3>(jm.idx_v + 3, jm.idx_v + 3) = -0.5 * skew<double>(w);
  }
  const ModelTpl<Dual> aug_d = aug.cast<Dual>();
  DataTpl<Dual> data(aug_d);
  VectorX<Dual> qd(aug.nq), vd(n), ud(nu), tau;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
  for (int col = 0; col < 2 * n + nu; ++col) {
    // a tangent direction of the configuration: dq/dxi_col = configuration_rate(q0, e_col)
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(aug.nq);
    if (col < n) {
      e.setZero();
      e[col] = 1;
      dq = configuration_rate<double>(aug, q, e);
    }
    for (int k = 0; k < aug.nq; ++k) qd[k] = Dual(q[k], dq[k]);
    for (int k = 0; k < n; ++k) vd[k] = Dual(v[k], n + k == col ? 1.0 : 0.0);
    for (int k = 0; k < nu; ++k) ud[k] = Dual(u[k], 2 * n + k == col ? 1.0 : 0.0);
    const VectorX<Dual>& a = compliant_forward_dynamics<Dual>(cm, aug_d, data, tau, qd, vd, ud);
    for (int r = 0; r < n; ++r) {
      if (col < 2 * n) s.A(n + r, col) = a[r].deriv();
      else s.B(n + r, col - 2 * n) = a[r].deriv();
    }
  }
  s.C = Eigen::MatrixXd::Identity(2 * n, 2 * n);
  s.D = Eigen::MatrixXd::Zero(2 * n, nu);
  return s;
}

}  // namespace flexdyn
