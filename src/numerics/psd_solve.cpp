// Rank-revealing dense solves (numerics/psd_solve.hpp).
#include "psd_solve.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>

namespace flexdyn {
namespace detail {

namespace {

template <class Rhs>
int psd_pinv(const Eigen::MatrixXd& A, const Rhs& b, double tol, Rhs& x) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double top = ev.size() ? std::max(ev.maxCoeff(), 0.0) : 0.0;
  Rhs c = es.eigenvectors().transpose() * b;
  int rank = 0;
  for (Eigen::Index k = 0; k < ev.size(); ++k) {
    if (ev[k] > tol * top && ev[k] > 0) {
      c.row(k) /= ev[k];
      ++rank;
    } else {
      c.row(k).setZero();
    }
  }
  x = es.eigenvectors() * c;
  return rank;
}

template <class Rhs>
int pinv(const Eigen::MatrixXd& A, const Rhs& b, double tol, Rhs& x) {
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
  cod.setThreshold(tol);
  x = cod.solve(b);
  return static_cast<int>(cod.rank());
}

}  // namespace

int psd_pinv_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tol, Eigen::VectorXd& x) {
  return psd_pinv(A, b, tol, x);
}
int psd_pinv_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double tol, Eigen::MatrixXd& X) {
  return psd_pinv(A, B, tol, X);
}
int pinv_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tol, Eigen::VectorXd& x) {
  return pinv(A, b, tol, x);
}
int pinv_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double tol, Eigen::MatrixXd& X) {
  return pinv(A, B, tol, X);
}

}  // namespace detail
}  // namespace flexdyn
