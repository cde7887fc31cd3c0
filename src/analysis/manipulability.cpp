// Jacobian performance measures (analysis/manipulability.hpp).
#include "flexdyn/analysis/manipulability.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/algorithm/rnea.hpp"
#include "flexdyn/exception.hpp"
#include "flexdyn/scalar/dual.hpp"

namespace flexdyn {

ManipulabilityKind manipulability_kind_from_string(const std::string& s) {
  if (s == "yoshikawa") return ManipulabilityKind::Yoshikawa;
  if (s == "inverse_condition") return ManipulabilityKind::InverseCondition;
  if (s == "condition") return ManipulabilityKind::Condition;
  if (s == "min_singular") return ManipulabilityKind::MinSingular;
  if (s == "harmonic_mean") return ManipulabilityKind::HarmonicMean;
  throw ArgumentError("unknown manipulability kind '" + s +
                      "' (yoshikawa, inverse_condition, condition, min_singular, harmonic_mean)");
}

TaskSpace task_space_from_string(const std::string& s) {
  if (s == "translational") return TaskSpace::Translational;
  if (s == "rotational") return TaskSpace::Rotational;
  if (s == "full") return TaskSpace::Full;
  throw ArgumentError("unknown task space '" + s + "' (translational, rotational, full, or a list of rows)");
}

namespace {

void check_jacobian(const Eigen::MatrixXd& J, const char* fn) {
  if (J.size() == 0) throw ArgumentError(std::string(fn) + ": the Jacobian is empty");
  if (!J.allFinite()) throw ArgumentError(std::string(fn) + ": the Jacobian has non-finite entries");
}

/// Singular values with the rank decision applied (values below the tolerance set to exactly 0).
/// The m singular values of an m x n Jacobian (padded with zeros when m > n: the task directions
/// no joint motion reaches), with the rank decision applied.
Eigen::VectorXd singular_values(const Eigen::JacobiSVD<Eigen::MatrixXd>& svd, double rank_tol, int* rank = nullptr,
                                Eigen::Index m = -1) {
  Eigen::VectorXd s = Eigen::VectorXd::Zero(std::max<Eigen::Index>(m, svd.singularValues().size()));
  s.head(svd.singularValues().size()) = svd.singularValues();
  const double cut = rank_tol * std::max(1.0, s.size() ? s[0] : 0.0);
  int r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    if (s[i] <= cut) s[i] = 0.0;
    else ++r;
  }
  if (rank) *rank = r;
  return s;
}

double measure_of(const Eigen::VectorXd& s, ManipulabilityKind kind) {
  const Eigen::Index m = s.size();
  const double smax = s[0], smin = s[m - 1];
  switch (kind) {
    case ManipulabilityKind::Yoshikawa: return s.prod();
    case ManipulabilityKind::InverseCondition: return smax > 0 ? smin / smax : 0.0;
    case ManipulabilityKind::Condition: return smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
    case ManipulabilityKind::MinSingular: return smin;
    case ManipulabilityKind::HarmonicMean: {
      if (smin <= 0) return 0.0;
      double sum = 0;
      for (Eigen::Index i = 0; i < m; ++i) sum += 1.0 / (s[i] * s[i]);
      return std::sqrt(double(m) / sum);
    }
  }
  return 0;
}


}  // namespace



double measure_of_singular_values(const Eigen::VectorXd& s, ManipulabilityKind kind) { return measure_of(s, kind); }

double manipulability(const Eigen::MatrixXd& J, ManipulabilityKind kind, double rank_tol) {
  check_jacobian(J, "manipulability");
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  return measure_of(singular_values(svd, rank_tol, nullptr, J.rows()), kind);
}

Ellipsoid manipulability_ellipsoid(const Eigen::MatrixXd& J, double rank_tol) {
  check_jacobian(J, "manipulability_ellipsoid");
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU);
  Ellipsoid e;
  e.axes = singular_values(svd, rank_tol, &e.rank, J.rows());
  e.directions = svd.matrixU();
  e.center = Eigen::VectorXd::Zero(J.rows());
  return e;
}

Eigen::MatrixXd task_jacobian(const Model& model, Data& data, const Eigen::VectorXd& q, int frame, const Task& task) {
  if (!(task.length_scale > 0) || !std::isfinite(task.length_scale))
    throw ArgumentError("task_jacobian: the length scale must be > 0 (m), got " + std::to_string(task.length_scale));
  compute_joint_jacobians(model, data, q);
  Matrix6X<double> J6(6, model.nv);
  frame_jacobian(model, data, frame, ReferenceFrame::LocalWorldAligned, J6);
  return task_rows(J6, task);
}

DynamicManipulability dynamic_ellipsoid(const Eigen::MatrixXd& J, const Eigen::MatrixXd& M, const Eigen::VectorXd& h,
                                        const Eigen::VectorXd& drift, double rank_tol, const char* fn) {
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success)
    throw ModelError(std::string(fn) + ": the mass matrix is not positive definite at this configuration");
  DynamicManipulability d;
  d.JMinv = llt.solve(J.transpose()).transpose();
  d.ellipsoid = manipulability_ellipsoid(d.JMinv, rank_tol);
  d.ellipsoid.center = drift - d.JMinv * h;
  d.measure = measure_of(d.ellipsoid.axes, ManipulabilityKind::Yoshikawa);
  return d;
}

DynamicManipulability dynamic_manipulability(const Model& model, Data& data, const Eigen::VectorXd& q,
                                             const Eigen::VectorXd& v, int frame, const Task& task,
                                             double rank_tol) {
  const Eigen::MatrixXd J = task_jacobian(model, data, q, frame, task);
  const Eigen::MatrixXd M = crba(model, data, q);
  const Eigen::VectorXd h = nonlinear_effects(model, data, q, v);
  // J_dot v: the frame's classical acceleration at q_dd = 0, world-aligned axes
  Matrix6X<double> a6(6, 1);
  a6.col(0) = frame_classical_acceleration(model, data, q, v, Eigen::VectorXd::Zero(model.nv), frame);
  return dynamic_ellipsoid(J, M, h, task_rows(a6, task).col(0), rank_tol, "dynamic_manipulability");
}

double measure_derivative(const Eigen::VectorXd& s, const Eigen::VectorXd& ds, ManipulabilityKind kind) {
  double g = 0;
  const Eigen::Index m = s.size();
  switch (kind) {
    case ManipulabilityKind::Yoshikawa:
      for (Eigen::Index i = 0; i < m; ++i) {
        double p = ds[i];
        for (Eigen::Index j = 0; j < m; ++j)
          if (j != i) p *= s[j];
        g += p;
      }
      break;
    case ManipulabilityKind::MinSingular: g = ds[m - 1]; break;
    case ManipulabilityKind::InverseCondition: g = (ds[m - 1] * s[0] - s[m - 1] * ds[0]) / (s[0] * s[0]); break;
    case ManipulabilityKind::Condition: g = (ds[0] * s[m - 1] - s[0] * ds[m - 1]) / (s[m - 1] * s[m - 1]); break;
    case ManipulabilityKind::HarmonicMean: {
      if (s[m - 1] <= 0) {  // the leading term sqrt(m) s_min at a singularity
        g = std::sqrt(double(m)) * ds[m - 1];
        break;
      }
      const double w = measure_of(s, kind);
      double sum = 0;
      for (Eigen::Index i = 0; i < m; ++i) sum += ds[i] / (s[i] * s[i] * s[i]);
      g = w * w * w / double(m) * sum;
      break;
    }
  }
  return g;
}

Eigen::VectorXd manipulability_gradient(const Model& model, const Eigen::VectorXd& q, int frame,
                                        ManipulabilityKind kind, const Task& task) {
  if (model.nq != model.nv)
    throw ArgumentError("manipulability_gradient: the model has joints whose configuration is not their angle "
                        "(free flyers, continuous joints); the gradient is taken for 1-DOF joints only");
  detail::check_size<double>(q, model.nq, "q", "manipulability_gradient");
  Data data(model);
  const Eigen::MatrixXd J = task_jacobian(model, data, q, frame, task);
  check_jacobian(J, "manipulability_gradient");
  if (J.rows() > J.cols())
    throw ArgumentError("manipulability_gradient: the task has more rows (" + std::to_string(J.rows()) +
                        ") than the arm has joints (" + std::to_string(J.cols()) + "): every measure is 0 there");
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd s = singular_values(svd, 1e-10);
  const Eigen::Index m = s.size();
  if (kind == ManipulabilityKind::Condition && s[m - 1] <= 0)
    throw ArgumentError("manipulability_gradient: the condition number is infinite at a singular configuration "
                        "(use inverse_condition)");
  const ModelTpl<Dual> md = model.cast<Dual>();
  DataTpl<Dual> dd(md);
  Eigen::VectorXd grad(model.nv);
  for (int k = 0; k < model.nv; ++k)  // the joints are the coordinates: dq = e_k
    grad[k] = measure_derivative(svd, s, task_jacobian_derivative(md, dd, q, Eigen::VectorXd::Unit(model.nq, k), frame, task),
                                 kind);
  return grad;
}

double measure_derivative(const Eigen::JacobiSVD<Eigen::MatrixXd>& svd, const Eigen::VectorXd& s,
                          const Eigen::MatrixXd& dJ, ManipulabilityKind kind) {
  Eigen::VectorXd ds(s.size());  // first-order perturbation of the singular values
  for (Eigen::Index i = 0; i < s.size(); ++i) ds[i] = svd.matrixU().col(i).dot(dJ * svd.matrixV().col(i));
  return measure_derivative(s, ds, kind);
}

Eigen::MatrixXd task_jacobian_derivative(const ModelTpl<Dual>& md, DataTpl<Dual>& dd, const Eigen::VectorXd& q,
                                         const Eigen::VectorXd& dq, int frame, const Task& task) {
  VectorX<Dual> qd(q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) qd[i] = Dual(q[i], dq[i]);
  compute_joint_jacobians(md, dd, qd);
  Matrix6X<Dual> J6(6, md.nv);
  frame_jacobian(md, dd, frame, ReferenceFrame::LocalWorldAligned, J6);
  const Matrix6X<double> dJ6 = J6.unaryExpr([](const Dual& x) { return x.deriv(); });
  return task_rows(dJ6, task);
}

namespace {

/// Gauss-Legendre nodes and weights on [-1, 1].
void gauss_legendre(int n, Eigen::VectorXd& x, Eigen::VectorXd& w) {
  x.resize(n);
  w.resize(n);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    x[i] = z;
    w[i] = 2 / ((1 - z * z) * dp * dp);
  }
}

/// sum_k w_k p(u_k) F(u_k) / sum_k w_k p(u_k) over a rule of resolution `level` on the sphere of R^m.
Eigen::MatrixXd sphere_rule(int m, int level, const std::function<double(const Eigen::VectorXd&)>& p,
                            const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& F) {
  Eigen::MatrixXd acc;
  double mass = 0;
  auto add = [&](const Eigen::VectorXd& u, double w) {
    const double pu = w * p(u);
    if (!std::isfinite(pu) || pu < 0)
      throw ArgumentError("direction density: the density must be finite and >= 0 (got " + std::to_string(pu / w) +
                          ")");
    if (pu == 0) return;
    const Eigen::MatrixXd Fu = F(u);
    if (acc.size() == 0) acc = Eigen::MatrixXd::Zero(Fu.rows(), Fu.cols());
    acc += pu * Fu;
    mass += pu;
  };
  if (m == 2) {
    const int n = 8 << level;
    for (int k = 0; k < n; ++k) {
      const double th = 2 * M_PI * (k + 0.5) / n;
      add((Eigen::VectorXd(2) << std::cos(th), std::sin(th)).finished(), 1.0);
    }
  } else {
    const int nz = 4 << level, nphi = 2 * nz;
    Eigen::VectorXd z, wz;
    gauss_legendre(nz, z, wz);
    for (int i = 0; i < nz; ++i) {
      const double r = std::sqrt(std::max(0.0, 1 - z[i] * z[i]));
      for (int k = 0; k < nphi; ++k) {
        const double ph = 2 * M_PI * (k + 0.5) / nphi;
        add((Eigen::VectorXd(3) << r * std::cos(ph), r * std::sin(ph), z[i]).finished(), wz[i]);
      }
    }
  }
  if (!(mass > 0)) throw ArgumentError("direction density: the density vanishes on the whole sphere");
  return acc / mass;
}

Eigen::MatrixXd adaptive_moment(int m, const std::function<double(const Eigen::VectorXd&)>& p,
                                const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& F, double tol,
                                double* error, const char* fn, double floor = 0.0) {
  if (m != 2 && m != 3)
    throw ArgumentError(std::string(fn) + ": direction densities are integrated on task spheres of dimension "
                        "2 or 3 (got m = " + std::to_string(m) + ")");
  if (!(tol > 0)) throw ArgumentError(std::string(fn) + ": tol must be > 0");
  Eigen::MatrixXd prev = sphere_rule(m, 0, p, F);
  for (int level = 1; level <= (m == 2 ? 16 : 8); ++level) {
    const Eigen::MatrixXd cur = sphere_rule(m, level, p, F);
    const double diff = (cur - prev).cwiseAbs().maxCoeff() / std::max({1e-300, floor, cur.cwiseAbs().maxCoeff()});
    if (error) *error = diff;
    if (diff < tol) return cur;
    prev = cur;
  }
  throw ConvergenceError(std::string(fn) + ": the quadrature did not reach the tolerance " + std::to_string(tol) +
                             " (the density is too concentrated; raise tol)");
}

}  // namespace

Eigen::MatrixXd direction_second_moment(int m, const std::function<double(const Eigen::VectorXd&)>& density,
                                        double tol, double* error) {
  return adaptive_moment(m, density, [](const Eigen::VectorXd& u) { return Eigen::MatrixXd(u * u.transpose()); },
                         tol, error, "direction_second_moment");
}

Eigen::MatrixXd deviation_second_moment(const Eigen::VectorXd& direction, double g, double tol, double* error) {
  const int m = static_cast<int>(direction.size());
  if (!(direction.norm() > 0) || !direction.allFinite())
    throw ArgumentError("deviation_second_moment: the nominal direction must be a finite non-zero vector");
  if (!(g >= 0) || !std::isfinite(g))
    throw ArgumentError("deviation_second_moment: the deviation magnitude g must be finite and >= 0");
  const Eigen::VectorXd e = direction.normalized();
  return adaptive_moment(
      m, [](const Eigen::VectorXd&) { return 1.0; },
      [&](const Eigen::VectorXd& u) {
        const Eigen::VectorXd x = u + g * e;
        const double nx = x.norm();
        if (nx < 1e-300) return Eigen::MatrixXd(Eigen::MatrixXd::Zero(m, m));
        const Eigen::VectorXd s = x / nx;
        return Eigen::MatrixXd(s * s.transpose());
      },
      tol, error, "deviation_second_moment");
}

namespace {

/// The ellipsoid {b + A tau : |tau| <= 1} in the SVD of A (m x k): singular values, directions.
struct EllipsoidSolve {
  Eigen::VectorXd s;
  Eigen::MatrixXd U;
  double quad(const Eigen::VectorXd& y, bool* reachable) const {  // y^T (A A^T)^+ y, reachability
    double v = 0;
    *reachable = true;
    for (Eigen::Index i = 0; i < s.size(); ++i) {
      const double c = U.col(i).dot(y);
      if (s[i] > 0) v += c * c / (s[i] * s[i]);
      else if (std::abs(c) > 1e-12 * (1 + y.norm())) *reachable = false;
    }
    return v;
  }
};

EllipsoidSolve ellipsoid_solve(const Eigen::MatrixXd& A, double rank_tol) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU);
  return {singular_values(svd, rank_tol, nullptr, A.rows()), svd.matrixU()};
}

}  // namespace

double direction_expectation(int m, const std::function<double(const Eigen::VectorXd&)>& density,
                             const std::function<double(const Eigen::VectorXd&)>& f, double tol, double* error,
                             double scale) {
  const std::function<double(const Eigen::VectorXd&)> p =
      density ? density : [](const Eigen::VectorXd&) { return 1.0; };
  const Eigen::MatrixXd e = adaptive_moment(
      m, p, [&](const Eigen::VectorXd& x) { return Eigen::MatrixXd::Constant(1, 1, f(x)); }, tol, error,
      "direction_expectation", scale);
  return e(0, 0);
}

double stochastic_manipulability(const Eigen::MatrixXd& J, const std::function<double(const Eigen::VectorXd&)>& density,
                                 double tol, double rank_tol, double* error) {
  check_jacobian(J, "stochastic_manipulability");
  const EllipsoidSolve E = ellipsoid_solve(J, rank_tol);
  return direction_expectation(static_cast<int>(J.rows()), density, [&](const Eigen::VectorXd& x) {
    bool ok = false;
    const double q = E.quad(x, &ok);
    return ok && q > 0 ? 1.0 / std::sqrt(q) : 0.0;
  }, tol, error);
}

double stochastic_dynamic_manipulability(const DynamicManipulability& dm,
                                         const std::function<double(const Eigen::VectorXd&)>& density, double tol,
                                         double rank_tol, double* error) {
  check_jacobian(dm.JMinv, "stochastic_dynamic_manipulability");
  const EllipsoidSolve E = ellipsoid_solve(dm.JMinv, rank_tol);
  const Eigen::VectorXd& b = dm.ellipsoid.center;
  return direction_expectation(static_cast<int>(dm.JMinv.rows()), density, [&](const Eigen::VectorXd& x) {
    // largest t >= 0 with (t x - b)^T W^+ (t x - b) <= 1: a t^2 - 2 c t + (e - 1) <= 0
    bool okx = false, okb = false;
    const double a = E.quad(x, &okx);
    E.quad(b, &okb);
    if (!okx || !okb || !(a > 0)) return 0.0;
    double c = 0, e = 0;
    for (Eigen::Index i = 0; i < E.s.size(); ++i)
      if (E.s[i] > 0) {
        const double ux = E.U.col(i).dot(x), ub = E.U.col(i).dot(b);
        c += ux * ub / (E.s[i] * E.s[i]);
        e += ub * ub / (E.s[i] * E.s[i]);
      }
    const double disc = c * c - a * (e - 1);
    if (disc < 0) return 0.0;
    return std::max(0.0, (c + std::sqrt(disc)) / a);
  }, tol, error);
}

double stochastic_singularity_measure(const Eigen::MatrixXd& J, const Eigen::MatrixXd& Sigma, double rank_tol,
                                      double damping) {
  if (!(damping >= 0) || !std::isfinite(damping))
    throw ArgumentError("stochastic_singularity_measure: damping must be finite and >= 0");
  check_jacobian(J, "stochastic_singularity_measure");
  const Eigen::Index m = J.rows();
  const Eigen::MatrixXd S = Sigma.size() ? Sigma : Eigen::MatrixXd(Eigen::MatrixXd::Identity(m, m) / double(m));
  if (S.rows() != m || S.cols() != m)
    throw ArgumentError("stochastic_singularity_measure: the second moment must be " + std::to_string(m) + " x " +
                        std::to_string(m));
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU);
  int r = 0;
  const Eigen::VectorXd sv = singular_values(svd, rank_tol, &r, m);
  if (damping > 0) {  // trace((I - U diag(s^2 / (s^2 + l^2)) U^T) Sigma)
    const Eigen::MatrixXd US = svd.matrixU().transpose() * S * svd.matrixU();
    double e = 0;
    for (Eigen::Index i = 0; i < m; ++i) e += US(i, i) * damping * damping / (sv[i] * sv[i] + damping * damping);
    return e;
  }
  const Eigen::MatrixXd Ur = svd.matrixU().leftCols(r);
  return S.trace() - (Ur.transpose() * S * Ur).trace();  // trace((I - U_r U_r^T) Sigma)
}

}  // namespace flexdyn
