// Rank-revealing dense solves (numerics/psd_solve.hpp).
#include "psd_solve.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>

namespace flexdyn {
namespace detail {

int psd_pinv_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tol, Eigen::VectorXd& x) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double top = ev.size() ? std::max(ev.maxCoeff(), 0.0) : 0.0;
  Eigen::VectorXd c = es.eigenvectors().transpose() * b;
  int rank = 0;
  for (Eigen::Index k = 0; k < ev.size(); ++k) {
    if (ev[k] > tol * top && ev[k] > 0) {
      c[k] /= ev[k];
      ++rank;
    } else {
      c[k] = 0;
    }
  }
  x = es.eigenvectors() * c;
  return rank;
}

int pinv_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tol, Eigen::VectorXd& x) {
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
  cod.setThreshold(tol);
  x = cod.solve(b);
  return static_cast<int>(cod.rank());
}

}  // namespace detail
}  // namespace flexdyn
