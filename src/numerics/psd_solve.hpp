// Internal: rank-revealing solves of the small dense systems of the constraint solvers (rigid
// loops, rigid contacts). Not installed.
#pragma once
#include <Eigen/Core>

namespace flexdyn {
namespace detail {

/// Pseudo-inverse solve of the symmetric positive semi-definite A x = b (eigenvalues below
/// tol * max dropped); returns the rank.
int psd_pinv_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tol, Eigen::VectorXd& x);
/// The same for every column of B at once (one decomposition).
int psd_pinv_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double tol, Eigen::MatrixXd& X);
/// Minimum-norm least-squares solve of the square, possibly singular A x = b by a complete
/// orthogonal decomposition (pivots below tol * the largest dropped); returns the rank.
int pinv_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tol, Eigen::VectorXd& x);
/// The same for every column of B at once (one decomposition).
int pinv_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double tol, Eigen::MatrixXd& X);

}  // namespace detail
}  // namespace flexdyn
