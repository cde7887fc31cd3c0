// Internal: linear-algebra helpers shared by the rigid-loop solvers (loop_closure.cpp,
// constrained_dynamics.cpp). Not installed.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flexdyn/closed_chain/loop_closure.hpp"
#include "../numerics/psd_solve.hpp"

namespace flexdyn {
namespace detail {

/// ArgumentError naming fn when q does not fit the tree or is not finite.
void check_loop_configuration(const RigidLoopModel& m, const Eigen::VectorXd& q, const char* fn);
/// The columns `cols` of J.
Eigen::MatrixXd columns(const Eigen::MatrixXd& J, const std::vector<int>& cols);

}  // namespace detail
}  // namespace flexdyn
