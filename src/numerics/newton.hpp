// Internal: the one Newton solver of flexdyn's nonlinear balances (static deflection of both
// compliant formulations). Not installed.
//
// Iterate x_{k+1} = x_k (+) t s_k with the Newton step s_k = -J(x_k)^-1 r(x_k) (minimum-norm
// least squares where J is singular: a joint resting inside its backlash clearance has no axial
// stiffness, so any position in the gap balances) and one line search for every caller:
// backtracking by halving, at most 20 times, accepting the first length that lowers max |r|;
// if none does (a residual that stays flat while a joint crosses its backlash gap), the full
// step. Converged when max |r| <= tolerance * scale, or when the step falls below 1e-14 (m, rad):
// the round-off floor of stiff springs, where no step can lower the residual any more.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace flexdyn {
namespace detail {

struct NewtonSystem {
  /// r(x); its size is the number of unknowns.
  std::function<Eigen::VectorXd(const Eigen::VectorXd& x)> residual;
  /// dr/ds at x (square), s the step coordinates of `retract`.
  std::function<Eigen::MatrixXd(const Eigen::VectorXd& x)> jacobian;
  /// x (+) s: the iterate moved by the step s (a vector space: x + s; a manifold: its retraction).
  std::function<Eigen::VectorXd(const Eigen::VectorXd& x, const Eigen::VectorXd& s)> retract;
  /// Names the unknown of residual entry k in error messages ("joint 'elbow'").
  std::function<std::string(Eigen::Index k)> describe;
};

struct NewtonSettings {
  double tolerance = 1e-10;
  double scale = 1.0;       ///< the residual's scale (1 + max |r| at the start, say)
  int max_iterations = 50;
  std::string what;         ///< "static_deflection: Newton iteration", for the error message
  bool throw_on_failure = true;  ///< false: return with converged = false (the caller may retry)
};

struct NewtonResult {
  Eigen::VectorXd x;
  int iterations = 0;
  double residual = 0;      ///< max |r| at x
  std::vector<double> residual_history;
  bool converged = true;
  Eigen::Index worst = -1;  ///< when not converged: the unknown with the largest residual
  std::string failure;      ///< when not converged: the ConvergenceError's message
};

/// The Newton step -J^-1 r, or the minimum-norm least-squares step where J is singular.
Eigen::VectorXd newton_step(const Eigen::MatrixXd& J, const Eigen::VectorXd& r);

/// Solves r(x) = 0 from x0; throws ConvergenceError naming the worst unknown after
/// settings.max_iterations, or when J cannot be inverted.
NewtonResult solve_newton(const NewtonSystem& system, const Eigen::VectorXd& x0, const NewtonSettings& settings);

}  // namespace detail
}  // namespace flexdyn
