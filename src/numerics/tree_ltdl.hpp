// Internal: the sparse factorization of a tree's joint-space inertia (RBDA §6.5, the LTDL
// algorithm): H = L^T D L with L unit lower triangular, where L's non-zeros are those of H below
// its diagonal (a dof and its ancestors): no fill-in, O(n d^2) for depth d instead of O(n^3).
// Not installed.
#pragma once
#include <vector>

#include <Eigen/Core>

#include "flexdyn/model/model.hpp"

namespace flexdyn {
namespace detail {

/// Per dof of v: the dof before it on its path to the root (-1: none), Featherstone's lambda(i).
std::vector<int> dof_parents(const Model& m);
/// In place: H (the lower triangle is read) becomes D on the diagonal and L below it. False when a
/// pivot is not positive (H not positive definite).
bool tree_ltdl(Eigen::MatrixXd& H, const std::vector<int>& lambda);
/// Every column of X becomes H^-1 X, with the factors of tree_ltdl.
void tree_ltdl_solve(const Eigen::MatrixXd& LD, const std::vector<int>& lambda, Eigen::Ref<Eigen::MatrixXd> X);

}  // namespace detail
}  // namespace flexdyn
