// Gradients dmeasure/dq of the dynamic and stochastic measures (SPEC §1.1-1.2, analysis/manipulability.hpp):
// forward-mode autodiff (Dual) along each joint direction of the task Jacobian, the mass matrix,
// the nonlinear effects and J_dot v, then the measure's own formula evaluated in Dual arithmetic
// (Cholesky solves instead of singular value decompositions, so every step is differentiable).
#include <Eigen/Cholesky>
#include <cmath>

#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/rnea.hpp"
#include "flexdyn/analysis/manipulability.hpp"
#include "flexdyn/scalar/dual.hpp"

namespace flexdyn {

namespace {

using MatD = MatrixX<Dual>;
using VecD = VectorX<Dual>;


/// The frame's task Jacobian and, for the dynamic measures, M, h and J_dot v, at q + eps e_k.
struct DualTask {
  MatD J, M;
  VecD h, Jdv;
};

DualTask dual_task(const ModelTpl<Dual>& md, DataTpl<Dual>& dd, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                   int k, int frame, const Task& task, bool dynamic) {
  VecD qd(q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) qd[i] = Dual(q[i], i == k ? 1.0 : 0.0);
  DualTask t;
  compute_joint_jacobians(md, dd, qd);
  Matrix6X<Dual> J6(6, md.nv);
  frame_jacobian(md, dd, frame, ReferenceFrame::LocalWorldAligned, J6);
  t.J = task_rows<Dual>(J6, task);
  if (!dynamic) return t;
  const VecD vd = v.cast<Dual>();
  t.M = crba(md, dd, qd);
  t.h = nonlinear_effects(md, dd, qd, vd);
  Matrix6X<Dual> a6(6, 1);
  a6.col(0) = frame_classical_acceleration<Dual>(md, dd, qd, vd, VecD(VecD::Zero(md.nv)), frame);  // J_dot v
  t.Jdv = task_rows<Dual>(a6, task).col(0);
  return t;
}

MatD spd_inverse(const MatD& A, bool* ok) {
  const Eigen::LLT<MatD> llt(A);
  *ok = llt.info() == Eigen::Success;
  return llt.solve(MatD::Identity(A.rows(), A.cols()));
}

/// sqrt(det(W)) of an SPD W by its Cholesky factor (0 when W is not positive definite).
Dual sqrt_det(const MatD& W) {
  const Eigen::LLT<MatD> llt(W);
  if (llt.info() != Eigen::Success) return Dual(0.0);
  Dual p(1.0);
  for (Eigen::Index i = 0; i < W.rows(); ++i) p *= llt.matrixLLT()(i, i);
  return p;
}

void check_gradient_request(const Model& model, const Eigen::VectorXd& q, int frame, const char* fn) {
  if (model.nq != model.nv)
    throw ArgumentError(std::string(fn) + ": the model has joints whose configuration is not their angle (free "
                        "flyers, continuous joints); the gradient is taken for 1-DOF joints only");
  detail::check_size<double>(q, model.nq, "q", fn);
  if (frame < 0 || frame >= model.nframes())
    throw ArgumentError(std::string(fn) + ": frame index " + std::to_string(frame) + " out of range");
}

/// E_P[f'(x)]: the expectation over task directions of a Dual integrand's derivative part, converged
/// relative to the size of the integrand's value (a derivative may vanish by symmetry).
double expected_derivative(int m, const std::function<double(const Eigen::VectorXd&)>& density,
                           const std::function<Dual(const Eigen::VectorXd&)>& f, double tol) {
  const double scale = direction_expectation(m, density, [&](const Eigen::VectorXd& x) {
    return std::abs(f(x).value());
  }, std::max(tol, 1e-3));
  return direction_expectation(m, density, [&](const Eigen::VectorXd& x) { return f(x).deriv(); }, tol, nullptr,
                               scale);
}

}  // namespace

Eigen::VectorXd dynamic_manipulability_gradient(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                int frame, const Task& task) {
  const char* fn = "dynamic_manipulability_gradient";
  check_gradient_request(model, q, frame, fn);
  detail::check_size<double>(v, model.nv, "v", fn);
  const ModelTpl<Dual> md = model.cast<Dual>();
  DataTpl<Dual> dd(md);
  Eigen::VectorXd g(model.nv);
  for (int k = 0; k < model.nv; ++k) {
    const DualTask t = dual_task(md, dd, q, v, k, frame, task, true);
    bool ok = false;
    const MatD A = t.J * spd_inverse(t.M, &ok);  // J M^-1
    if (!ok) throw ModelError(std::string(fn) + ": the mass matrix is not positive definite");
    const Dual w = sqrt_det(MatD(A * A.transpose()));
    g[k] = w.value() > 0 ? w.deriv() : 0.0;  // not differentiable where the measure vanishes
  }
  return g;
}

Eigen::VectorXd stochastic_singularity_measure_gradient(const Model& model, const Eigen::VectorXd& q, int frame,
                                                        const Task& task, const Eigen::MatrixXd& Sigma, double damping) {
  const char* fn = "stochastic_singularity_measure_gradient";
  check_gradient_request(model, q, frame, fn);
  if (!(damping >= 0) || !std::isfinite(damping)) throw ArgumentError(std::string(fn) + ": damping must be finite and >= 0");
  Eigen::VectorXd g = Eigen::VectorXd::Zero(model.nv);
  if (damping == 0) return g;  // E_s = (rank deficiency) / m is piecewise constant: zero almost everywhere
  const ModelTpl<Dual> md = model.cast<Dual>();
  DataTpl<Dual> dd(md);
  for (int k = 0; k < model.nv; ++k) {
    const DualTask t = dual_task(md, dd, q, Eigen::VectorXd::Zero(model.nv), k, frame, task, false);
    const Eigen::Index m = t.J.rows();
    const MatD S = Sigma.size() ? MatD(Sigma.cast<Dual>()) : MatD(MatD::Identity(m, m) * Dual(1.0 / double(m)));
    if (S.rows() != m || S.cols() != m)
      throw ArgumentError(std::string(fn) + ": the second moment must be " + std::to_string(m) + " x " + std::to_string(m));
    // E_s = trace((I - G (G + l^2 I)^-1) Sigma) = l^2 trace((G + l^2 I)^-1 Sigma), G = J J^T
    bool ok = false;
    const MatD Ginv = spd_inverse(MatD(t.J * t.J.transpose() + MatD::Identity(m, m) * Dual(damping * damping)), &ok);
    g[k] = (Dual(damping * damping) * (Ginv * S).trace()).deriv();
  }
  return g;
}

Eigen::VectorXd stochastic_manipulability_gradient(const Model& model, const Eigen::VectorXd& q, int frame,
                                                   const Task& task,
                                                   const std::function<double(const Eigen::VectorXd&)>& density,
                                                   double tol) {
  const char* fn = "stochastic_manipulability_gradient";
  check_gradient_request(model, q, frame, fn);
  const ModelTpl<Dual> md = model.cast<Dual>();
  DataTpl<Dual> dd(md);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(model.nv);
  for (int k = 0; k < model.nv; ++k) {
    const DualTask t = dual_task(md, dd, q, Eigen::VectorXd::Zero(model.nv), k, frame, task, false);
    bool ok = false;
    const MatD Ginv = spd_inverse(MatD(t.J * t.J.transpose()), &ok);
    if (!ok) return g;  // rank-deficient: every direction outside the range has radius 0
    g[k] = expected_derivative(static_cast<int>(t.J.rows()), density, [&](const Eigen::VectorXd& x) {
      const VecD xd = x.cast<Dual>();
      return Dual(1.0) / sqrt(Dual(xd.dot(Ginv * xd)));  // r(x) = (x^T G^-1 x)^-1/2
    }, tol);
  }
  return g;
}

Eigen::VectorXd stochastic_dynamic_manipulability_gradient(const Model& model, const Eigen::VectorXd& q,
                                                           const Eigen::VectorXd& v, int frame, const Task& task,
                                                           const std::function<double(const Eigen::VectorXd&)>& density,
                                                           double tol) {
  const char* fn = "stochastic_dynamic_manipulability_gradient";
  check_gradient_request(model, q, frame, fn);
  detail::check_size<double>(v, model.nv, "v", fn);
  const ModelTpl<Dual> md = model.cast<Dual>();
  DataTpl<Dual> dd(md);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(model.nv);
  for (int k = 0; k < model.nv; ++k) {
    const DualTask t = dual_task(md, dd, q, v, k, frame, task, true);
    bool ok = false;
    const MatD A = t.J * spd_inverse(t.M, &ok);
    if (!ok) throw ModelError(std::string(fn) + ": the mass matrix is not positive definite");
    const VecD b = t.Jdv - A * t.h;  // the ellipsoid's centre
    const MatD Winv = spd_inverse(MatD(A * A.transpose()), &ok);
    if (!ok) return g;
    const VecD Wb = Winv * b;
    const Dual e = b.dot(Wb);
    g[k] = expected_derivative(static_cast<int>(A.rows()), density, [&](const Eigen::VectorXd& x) {
      // the largest t >= 0 with (t x - b)^T W^-1 (t x - b) <= 1
      const VecD xd = x.cast<Dual>();
      const Dual a = xd.dot(Winv * xd), c = xd.dot(Wb);
      const Dual disc = c * c - a * (e - Dual(1.0));
      if (disc.value() < 0) return Dual(0.0);
      const Dual tx = (c + sqrt(disc)) / a;
      return tx.value() > 0 ? tx : Dual(0.0);
    }, tol);
  }
  return g;
}

}  // namespace flexdyn
