// Point-to-point acceleration profiles and cubic splines (simulation/trajectory.hpp).
#include "flexdyn/simulation/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "flexdyn/exception.hpp"

namespace flexdyn {

AccelerationProfile acceleration_profile_from_string(const std::string& name) {
  if (name == "second_degree") return AccelerationProfile::SecondDegree;
  if (name == "bang_bang") return AccelerationProfile::BangBang;
  if (name == "triangular") return AccelerationProfile::Triangular;
  throw ArgumentError("unknown acceleration profile '" + name + "' (second_degree, bang_bang, triangular)");
}

void PointToPointTrajectory::shape(AccelerationProfile p, double tau, double& s, double& ds, double& dds) {
  if (tau <= 0) { s = ds = dds = 0; return; }
  if (tau >= 1) { s = 1; ds = dds = 0; return; }
  const bool second_half = tau > 0.5;
  const double u = second_half ? 1 - tau : tau;  // the second half mirrors the first
  switch (p) {
    case AccelerationProfile::SecondDegree:  // a = 96 u (1/2 - u)
      dds = 48 * u - 96 * u * u;
      ds = 24 * u * u - 32 * u * u * u;
      s = 8 * u * u * u - 8 * u * u * u * u;
      break;
    case AccelerationProfile::BangBang:  // a = 4
      dds = 4;
      ds = 4 * u;
      s = 2 * u * u;
      break;
    case AccelerationProfile::Triangular:  // peak 8 at u = 1/4
      if (u <= 0.25) {
        dds = 32 * u;
        ds = 16 * u * u;
        s = 16 * u * u * u / 3;
      } else {
        dds = 16 - 32 * u;
        ds = 16 * u - 16 * u * u - 2;
        s = 8 * u * u - 16 * u * u * u / 3 - 2 * u + 1.0 / 6.0;
      }
      break;
  }
  if (second_half) {
    s = 1 - s;
    dds = -dds;
  }
}

PointToPointTrajectory::PointToPointTrajectory(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double duration,
                                               AccelerationProfile profile, double t0)
    : q0_(q0), q1_(q1), T_(duration), t0_(t0), profile_(profile) {
  if (q0.size() != q1.size())
    throw ArgumentError("PointToPointTrajectory: q0 has size " + std::to_string(q0.size()) + ", q1 " +
                        std::to_string(q1.size()));
  if (!(duration > 0) || !std::isfinite(duration))
    throw ArgumentError("PointToPointTrajectory: duration must be > 0, got " + std::to_string(duration));
  if (!q0.allFinite() || !q1.allFinite()) throw ArgumentError("PointToPointTrajectory: q0 or q1 is not finite");
}

void PointToPointTrajectory::evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const {
  double s, ds, dds;
  shape(profile_, (t - t0_) / T_, s, ds, dds);
  const Eigen::VectorXd dq = q1_ - q0_;
  q = q0_ + s * dq;
  qd = (ds / T_) * dq;
  qdd = (dds / (T_ * T_)) * dq;
}

SplineTrajectory::SplineTrajectory(const Eigen::VectorXd& times, const Eigen::MatrixXd& points)
    : t_(times), q_(points) {
  const Eigen::Index K = times.size();
  if (K < 2 || points.rows() != K)
    throw ArgumentError("SplineTrajectory: need at least 2 knots and one row of points per knot (got " +
                        std::to_string(K) + " times, " + std::to_string(points.rows()) + " rows)");
  for (Eigen::Index k = 1; k < K; ++k)
    if (!(times[k] > times[k - 1]))
      throw ArgumentError("SplineTrajectory: knot times must be strictly increasing (t[" + std::to_string(k) + "])");
  if (!times.allFinite() || !points.allFinite()) throw ArgumentError("SplineTrajectory: non-finite knots");
  // natural spline: tridiagonal system for the second derivatives (Thomas algorithm)
  m_ = Eigen::MatrixXd::Zero(K, points.cols());
  if (K == 2) return;
  const Eigen::Index n = K - 2;
  Eigen::VectorXd diag(n), upper(n), lower(n);
  Eigen::MatrixXd rhs(n, points.cols());
  for (Eigen::Index i = 1; i <= n; ++i) {
    const double h0 = times[i] - times[i - 1], h1 = times[i + 1] - times[i];
    lower[i - 1] = h0 / 6;
    diag[i - 1] = (h0 + h1) / 3;
    upper[i - 1] = h1 / 6;
    rhs.row(i - 1) = (points.row(i + 1) - points.row(i)) / h1 - (points.row(i) - points.row(i - 1)) / h0;
  }
  for (Eigen::Index i = 1; i < n; ++i) {
    const double w = lower[i] / diag[i - 1];
    diag[i] -= w * upper[i - 1];
    rhs.row(i) -= w * rhs.row(i - 1);
  }
  m_.row(n) = rhs.row(n - 1) / diag[n - 1];
  for (Eigen::Index i = n - 2; i >= 0; --i) m_.row(i + 1) = (rhs.row(i) - upper[i] * m_.row(i + 2)) / diag[i];
}

void SplineTrajectory::evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const {
  const Eigen::Index K = t_.size();
  if (t <= t_[0] || t >= t_[K - 1]) {
    q = (t <= t_[0] ? q_.row(0) : q_.row(K - 1)).transpose();
    qd = Eigen::VectorXd::Zero(q_.cols());
    qdd = Eigen::VectorXd::Zero(q_.cols());
    return;
  }
  const Eigen::Index k = std::upper_bound(t_.data(), t_.data() + K, t) - t_.data() - 1;
  const double h = t_[k + 1] - t_[k], a = (t_[k + 1] - t) / h, b = (t - t_[k]) / h;
  const Eigen::VectorXd y0 = q_.row(k).transpose(), y1 = q_.row(k + 1).transpose();
  const Eigen::VectorXd m0 = m_.row(k).transpose(), m1 = m_.row(k + 1).transpose();
  q = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6);
  qd = (y1 - y0) / h + ((1 - 3 * a * a) * m0 + (3 * b * b - 1) * m1) * (h / 6);
  qdd = a * m0 + b * m1;
}

StackedTrajectory::StackedTrajectory(std::vector<std::shared_ptr<const Trajectory>> parts) : parts_(std::move(parts)) {
  if (parts_.empty()) throw ArgumentError("StackedTrajectory: needs at least one trajectory");
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    if (!parts_[i]) throw ArgumentError("StackedTrajectory: part " + std::to_string(i) + " is None");
    n_ += parts_[i]->size();
  }
}

void StackedTrajectory::evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const {
  q.resize(n_);
  qd.resize(n_);
  qdd.resize(n_);
  Eigen::VectorXd a, b, c;
  Eigen::Index i = 0;
  for (const auto& p : parts_) {
    p->evaluate(t, a, b, c);
    q.segment(i, a.size()) = a;
    qd.segment(i, a.size()) = b;
    qdd.segment(i, a.size()) = c;
    i += a.size();
  }
}

}  // namespace flexdyn
