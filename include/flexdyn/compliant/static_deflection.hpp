// Static deflection of a compliant robot (the seed's initial deformation
// problem, SPEC §1.3 / Fig 7.6): with the motor angles held at q (rotor angles
// theta = N q, rigid joints at q), find the link poses where the springs
// balance gravity and an optional wrench on a frame:
//   r(x) = g_FF(x) - J_f^T w - tau_spring_FF(x) = 0    (free-flyer rows of the augmented tree)
// Newton's method: the Jacobian dr/dx (right perturbations of each link pose)
// is computed exactly by forward-mode autodiff (Dual), one O(n) sweep per column.
// The seed's fixed-point iteration (invert each joint's spring, d = K^-1 f,
// delta = K^-1 n) is available as Method::FixedPoint: it keeps only the 6x6
// diagonal blocks of that Jacobian.
#pragma once
#include <string>

#include "flexdyn/compliant/model.hpp"

namespace flexdyn {

/// Raised when an iteration does not converge; the message gives the residual and the joint.
class ConvergenceError : public Error {
 public:
  using Error::Error;
};

struct StaticDeflectionOptions {
  enum class Method { Newton, FixedPoint };
  Method method = Method::Newton;
  double tolerance = 1e-9;   ///< on max |r| relative to 1 + max |g| (N, N m); also converged when the
                             ///< Newton step falls below 1e-14 (m, rad): the round-off floor of stiff springs
  int max_iterations = 50;
  int frame = -1;            ///< frame of the external wrench (-1: none)
  Eigen::Matrix<double, 6, 1> wrench = Eigen::Matrix<double, 6, 1>::Zero();
  ///< [force; moment] acting at the frame origin, world axes
};

struct StaticDeflectionResult {
  Eigen::VectorXd q;        ///< augmented configuration at equilibrium
  Eigen::VectorXd u;        ///< motor inputs that hold it (rotor torque for gear drive), size nu
  int iterations = 0;
  double residual = 0;      ///< max |r| at the solution (N or N m)
  std::vector<double> residual_history;
};

namespace detail {
/// The Newton step -J^-1 r of both static-deflection solvers; where J is singular (a joint resting
/// inside its backlash clearance) the minimum-norm least-squares step.
Eigen::VectorXd static_newton_step(const Eigen::MatrixXd& J, const Eigen::VectorXd& r);
}  // namespace detail

StaticDeflectionResult static_deflection(const CompliantModel& cm, const Eigen::VectorXd& q_rigid,
                                         const StaticDeflectionOptions& options = StaticDeflectionOptions());

}  // namespace flexdyn
