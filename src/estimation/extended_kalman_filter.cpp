#include "flexdyn/estimation/extended_kalman_filter.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <unsupported/Eigen/MatrixFunctions>

#include "flexdyn/algorithm/aba.hpp"
#include "flexdyn/compliant/dynamics.hpp"
#include "flexdyn/model/configuration.hpp"
#include "flexdyn/drivetrain/dynamics.hpp"
#include "flexdyn/exception.hpp"
#include "flexdyn/model/data.hpp"
#include "flexdyn/small_deformation/data.hpp"
#include "flexdyn/small_deformation/dynamics.hpp"
#include "../numerics/number_text.hpp"

namespace flexdyn {

namespace {

const char* kFn = "ExtendedKalmanFilter";

void check_matrix(const Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols, const char* name) {
  if (M.rows() != rows || M.cols() != cols)
    throw ArgumentError(std::string(kFn) + ": " + name + " is " + std::to_string(M.rows()) + " x " +
                        std::to_string(M.cols()) + ", needs " + std::to_string(rows) + " x " + std::to_string(cols));
  if (!M.allFinite()) throw ArgumentError(std::string(kFn) + ": " + name + " has non-finite entries");
}

/// Symmetric, and positive definite (strict) or semidefinite.
void check_covariance(const Eigen::MatrixXd& M, Eigen::Index n, const char* name, bool strict) {
  check_matrix(M, n, n, name);
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
    throw ArgumentError(std::string(kFn) + ": " + name + " is not symmetric");
  if (n == 0) return;
  const double lowest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff();
  if (strict ? !(lowest > 0) : lowest < -1e-12 * scale)
    throw ArgumentError(std::string(kFn) + ": " + name + " is not positive " + (strict ? "definite" : "semidefinite") +
                        " (smallest eigenvalue " + detail::number(lowest) + ")");
}

void check_vector(const Eigen::VectorXd& x, Eigen::Index n, const char* name) {
  if (x.size() != n)
    throw ArgumentError(std::string(kFn) + ": " + name + " has size " + std::to_string(x.size()) + ", needs " +
                        std::to_string(n));
  for (Eigen::Index k = 0; k < n; ++k)
    if (!std::isfinite(x[k]))
      throw ArgumentError(std::string(kFn) + ": " + name + "[" + std::to_string(k) + "] is " + detail::number(x[k]) +
                          " (a finite value is needed)");
}

/// x = (q, v), x' = (v, accel(q, v, u)): the rates of a second-order model with n coordinates.
template <typename Accel>
ExtendedKalmanFilter::Rates second_order(int n, Accel accel) {
  return [n, accel](const VectorX<Dual>& x, const VectorX<Dual>& u) {
    const VectorX<Dual> q = x.head(n), v = x.tail(n);
    VectorX<Dual> r(2 * n);
    r << v, accel(q, v, u);
    return r;
  };
}

}  // namespace

ExtendedKalmanFilter::ExtendedKalmanFilter(int nx, int nu, Rates f, const Eigen::MatrixXd& H, const Eigen::MatrixXd& Q,
                                           const Eigen::MatrixXd& R, const Eigen::VectorXd& x0,
                                           const Eigen::MatrixXd& P0)
    : nx_(nx), nu_(nu), f_(std::move(f)), H_(H), Q_(Q), R_(R) {
  if (nx <= 0 || nu < 0) throw ArgumentError(std::string(kFn) + ": needs nx > 0 and nu >= 0");
  if (!f_) throw ArgumentError(std::string(kFn) + ": no rates function");
  if (H.cols() != nx || H.rows() == 0)
    throw ArgumentError(std::string(kFn) + ": H is " + std::to_string(H.rows()) + " x " + std::to_string(H.cols()) +
                        ", needs at least one row and " + std::to_string(nx) + " columns");
  check_matrix(H, H.rows(), nx, "H");
  check_covariance(Q, nx, "Q", false);
  check_covariance(R, H.rows(), "R", true);
  check_vector(x0, nx_, "x0");
  check_covariance(P0, nx_, "P0", false);
  set_state(x0, P0);
}

void ExtendedKalmanFilter::set_state(const Eigen::VectorXd& x, const Eigen::MatrixXd& P) {
  check_vector(x, nx_, "x");
  check_covariance(P, nx_, "P", false);
  x_ = x;
  P_ = P;
}

void ExtendedKalmanFilter::rates(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& f,
                                 Eigen::MatrixXd& F) const {
  VectorX<Dual> xd(nx_), ud(nu_);
  for (int k = 0; k < nu_; ++k) ud[k] = Dual(u[k], 0.0);
  f.resize(nx_);
  F.resize(nx_, nx_);
  for (int col = 0; col < nx_; ++col) {
    for (int k = 0; k < nx_; ++k) xd[k] = Dual(x[k], k == col ? 1.0 : 0.0);
    const VectorX<Dual> r = f_(xd, ud);
    if (r.size() != nx_)
      throw ArgumentError(std::string(kFn) + ": the rates function returned " + std::to_string(r.size()) +
                          " entries, needs " + std::to_string(nx_));
    for (int row = 0; row < nx_; ++row) {
      F(row, col) = r[row].deriv();
      if (col == 0) f[row] = r[row].value();
    }
  }
}

void ExtendedKalmanFilter::predict(double dt, const Eigen::VectorXd& u, int substeps) {
  if (!(dt > 0 && std::isfinite(dt))) throw ArgumentError(std::string(kFn) + ".predict: dt = " + detail::number(dt) + " (must be > 0)");
  check_vector(u, nu_, "u");
  if (substeps < 0) throw ArgumentError(std::string(kFn) + ".predict: substeps must be >= 0");
  Eigen::VectorXd f;
  Eigen::MatrixXd F;
  if (substeps == 0) {  // RK4 is stable to |h lambda| ~ 2.8: h rho(F) <= 1
    rates(x_, u, f, F);
    const double rho = F.eigenvalues().cwiseAbs().maxCoeff();
    substeps = static_cast<int>(std::min(1e6, std::max(1.0, std::ceil(dt * rho))));
  }
  const double h = dt / substeps;
  const int n = nx_;
  Eigen::VectorXd k1, k2, k3, k4;
  Eigen::MatrixXd F2, M(2 * n, 2 * n);
  for (int s = 0; s < substeps; ++s) {
    // the covariance by the substep's transition, Van Loan's block exponential with F at its start:
    // exp([-F Q; 0 F^T] h) = [. E12; 0 E22], Phi = E22^T, Q_d = Phi E12 (both exact for a linear f,
    // and P stays symmetric positive: Phi P Phi^T + Q_d)
    rates(x_, u, k1, F);
    M.setZero();
    M.topLeftCorner(n, n) = -F * h;
    M.topRightCorner(n, n) = Q_ * h;
    M.bottomRightCorner(n, n) = F.transpose() * h;
    const Eigen::MatrixXd E = M.exp();
    const Eigen::MatrixXd Phi = E.bottomRightCorner(n, n).transpose();
    Eigen::MatrixXd Qd = Phi * E.topRightCorner(n, n);
    Qd = 0.5 * (Qd + Qd.transpose()).eval();
    P_ = Phi * P_ * Phi.transpose() + Qd;
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    // the mean by classical RK4
    rates(x_ + 0.5 * h * k1, u, k2, F2);
    rates(x_ + 0.5 * h * k2, u, k3, F2);
    rates(x_ + h * k3, u, k4, F2);
    x_ += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (project_) project_(x_, P_);
  }
  t_ += dt;
  if (!x_.allFinite() || !P_.allFinite())
    throw SimulationError(std::string(kFn) + ".predict: the estimate or its covariance is not finite at t = " +
                          detail::number(t_) + " s (" + std::to_string(substeps) + " substeps of " + detail::number(h) +
                          " s: give more substeps)");
}

void ExtendedKalmanFilter::update(const Eigen::VectorXd& y) {
  check_vector(y, ny(), "y (the measurement)");
  innovation_ = y - H_ * x_;
  S_ = H_ * P_ * H_.transpose() + R_;
  const Eigen::LLT<Eigen::MatrixXd> llt(S_);
  if (llt.info() != Eigen::Success)
    throw SimulationError(std::string(kFn) + ".update: the innovation covariance H P H^T + R is not positive definite at t = " +
                          detail::number(t_) + " s");
  K_ = llt.solve(H_ * P_).transpose();  // P H^T S^-1 (S and P symmetric)
  x_ += K_ * innovation_;
  const Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(nx_, nx_) - K_ * H_;
  P_ = I_KH * P_ * I_KH.transpose() + K_ * R_ * K_.transpose();
  if (project_) project_(x_, P_);
}

ExtendedKalmanFilter ExtendedKalmanFilter::drivetrain(const DrivetrainModel& m, const Eigen::MatrixXd& H,
                                                      const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                                      const Eigen::VectorXd& x0, const Eigen::MatrixXd& P0,
                                                      double friction_epsilon) {
  m.check();
  auto model = std::make_shared<const DrivetrainModel>(m);
  const DrivetrainLayout L = m.layout();
  const int ny = L.accounts;
  const FrictionMode mode = friction_epsilon > 0 ? FrictionMode::Regularised : FrictionMode::Sign;
  auto modes = std::make_shared<const std::vector<FrictionMode>>(static_cast<std::size_t>(L.n), mode);
  Rates f = [model, L, ny, modes, friction_epsilon](const VectorX<Dual>& x, const VectorX<Dual>& u) {
    VectorX<Dual> whole = VectorX<Dual>::Zero(L.size), xd;
    whole.head(ny) = x;
    DrivetrainTorques<Dual> tq;
    drivetrain_rates<Dual>(*model, L, whole, u, *modes, friction_epsilon, xd, tq);
    return VectorX<Dual>(xd.head(ny));
  };
  return ExtendedKalmanFilter(ny, m.nu(), std::move(f), H, Q, R, x0, P0);
}

ExtendedKalmanFilter ExtendedKalmanFilter::rigid(const Model& model, const Eigen::MatrixXd& H, const Eigen::MatrixXd& Q,
                                                 const Eigen::MatrixXd& R, const Eigen::VectorXd& x0,
                                                 const Eigen::MatrixXd& P0) {
  for (int i = 1; i < model.njoints; ++i) {
    const JointType t = model.joints[static_cast<std::size_t>(i)].type;
    if (t != JointType::Revolute && t != JointType::Prismatic)
      throw ArgumentError(std::string(kFn) + ".rigid: joint '" + model.names[static_cast<std::size_t>(i)] +
                          "' is not revolute or prismatic: its coordinates are not a vector space");
  }
  // the model is shared (read only); every evaluation has its own scratch data, so copies of the
  // filter (a controller's) never share mutable state
  auto md = std::make_shared<const ModelTpl<Dual>>(model.cast<Dual>());
  const int n = model.nv;
  Rates f = second_order(n, [md](const VectorX<Dual>& q, const VectorX<Dual>& v, const VectorX<Dual>& u) {
    DataTpl<Dual> dd(*md);
    return VectorX<Dual>(aba<Dual>(*md, dd, q, v, u));
  });
  return ExtendedKalmanFilter(2 * n, n, std::move(f), H, Q, R, x0, P0);
}

ExtendedKalmanFilter ExtendedKalmanFilter::small_deformation(const SmallDeformationModel& sm, const Eigen::MatrixXd& H,
                                                             const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                                             const Eigen::VectorXd& x0, const Eigen::MatrixXd& P0) {
  auto model = std::make_shared<const SmallDeformationModel>(sm);
  const int n = sm.nx();
  Rates f = second_order(n, [model](const VectorX<Dual>& q, const VectorX<Dual>& v, const VectorX<Dual>& u) {
    SmallDeformationDataTpl<Dual> dd(*model);
    return VectorX<Dual>(small_deformation_forward_dynamics<Dual>(*model, dd, q, v, u));
  });
  return ExtendedKalmanFilter(2 * n, sm.nu(), std::move(f), H, Q, R, x0, P0);
}

ExtendedKalmanFilter ExtendedKalmanFilter::compliant(const CompliantModel& cm, const Eigen::MatrixXd& H,
                                                     const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                                     const Eigen::VectorXd& x0, const Eigen::MatrixXd& P0) {
  const int nq = cm.nq(), nv = cm.nv();
  check_vector(x0, nq + nv, "x0");
  check_configuration(cm.augmented, x0.head(nq), "ExtendedKalmanFilter.compliant: x0");
  auto model = std::make_shared<const CompliantModel>(cm);
  auto md = std::make_shared<const ModelTpl<Dual>>(cm.augmented.cast<Dual>());
  // the links' quaternions enter the dynamics normalised: the rates do not depend on their norm,
  // so the filter cannot explain a measurement by a quaternion's length
  std::vector<int> quaternions;
  for (int i = 1; i < cm.augmented.njoints; ++i)
    if (cm.augmented.joints[static_cast<std::size_t>(i)].type == JointType::FreeFlyer)
      quaternions.push_back(cm.augmented.joints[static_cast<std::size_t>(i)].idx_q + 3);
  Rates f = [model, md, nq, nv, quaternions](const VectorX<Dual>& x, const VectorX<Dual>& u) {
    const VectorX<Dual> v = x.tail(nv);
    VectorX<Dual> q = x.head(nq);
    for (const int k : quaternions) {
      using std::sqrt;
      const Dual norm = sqrt(q.segment<4>(k).squaredNorm());
      q.segment<4>(k) /= norm;
    }
    DataTpl<Dual> dd(*md);
    VectorX<Dual> tau, r(nq + nv);
    r << configuration_rate<Dual>(*md, x.head(nq), v), compliant_forward_dynamics<Dual>(*model, *md, dd, tau, q, v, u);
    return r;
  };
  ExtendedKalmanFilter filter(nq + nv, cm.nu(), std::move(f), H, Q, R, x0, P0);
  filter.set_projection([quaternions](Eigen::VectorXd& x, Eigen::MatrixXd& P) {
    for (const int k : quaternions) {
      x.segment<4>(k).normalize();
      const Eigen::Vector4d n = x.segment<4>(k);
      // P <- Pi P Pi^T with Pi = 1 - n n^T on this block: rows, then columns
      const Eigen::RowVectorXd nP = n.transpose() * P.middleRows<4>(k);
      P.middleRows<4>(k) -= n * nP;
      const Eigen::VectorXd Pn = P.middleCols<4>(k) * n;
      P.middleCols<4>(k) -= Pn * n.transpose();
    }
    P = 0.5 * (P + P.transpose()).eval();
  });
  return filter;
}

}  // namespace flexdyn
