// Internal: linear-algebra helpers shared by the rigid-loop solvers (loop_closure.cpp,
// constrained_dynamics.cpp). Not installed.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flexdyn/closed_chain/loop_closure.hpp"

namespace flexdyn {
namespace detail {

/// ArgumentError naming fn when q does not fit the tree or is not finite.
void check_loop_configuration(const RigidLoopModel& m, const Eigen::VectorXd& q, const char* fn);
/// Pseudo-inverse solve of the symmetric positive semi-definite A x = b (eigenvalues below
/// tol * max dropped); returns the rank.
int psd_pinv_solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double tol, Eigen::VectorXd& x);
/// The columns `cols` of J.
Eigen::MatrixXd columns(const Eigen::MatrixXd& J, const std::vector<int>& cols);

}  // namespace detail
}  // namespace flexdyn
