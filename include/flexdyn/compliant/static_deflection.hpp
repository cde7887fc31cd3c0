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
#include <vector>

#include "flexdyn/compliant/model.hpp"

namespace flexdyn {

struct StaticDeflectionOptions {
  enum class Method { Newton, FixedPoint };
  Method method = Method::Newton;
  double tolerance = 1e-10;  ///< on max |r| relative to 1 + max |r| at the start (N, N m); also converged
                             ///< when the Newton step falls below 1e-14 (m, rad): the round-off floor
                             ///< of stiff springs
  int max_iterations = 50;
  int frame = -1;            ///< frame of the external wrench (-1: none; exact model only)
  Eigen::Matrix<double, 6, 1> wrench = Eigen::Matrix<double, 6, 1>::Zero();
  ///< [force; moment] acting at the frame origin, world axes
};

/// StaticDeflectionOptions::Method from "newton" or "fixed_point" (ArgumentError otherwise).
StaticDeflectionOptions::Method static_deflection_method_from_string(const std::string& s);

/// The equilibrium of either compliant formulation.
struct StaticDeflectionResult {
  Eigen::VectorXd q;        ///< the model's configuration at equilibrium: the augmented q (CompliantModel)
                            ///< or the state x (SmallDeformationModel)
  Eigen::VectorXd u;        ///< motor inputs that hold it (rotor torque for gear drive), size nu
  int iterations = 0;
  double residual = 0;      ///< max |r| at the solution (N or N m)
  std::vector<double> residual_history;
};

/// Static deflection of the exact model under gravity (and options.wrench on options.frame) with
/// the motor-side configuration held at q_rigid (a configuration of cm.rigid). Gear-driven and
/// rigid joints; throws ModelError for direct-drive and passive compliant joints, ConvergenceError
/// naming the joint if Newton's method does not converge.
StaticDeflectionResult static_deflection(const CompliantModel& cm, const Eigen::VectorXd& q_rigid,
                                         const StaticDeflectionOptions& options = StaticDeflectionOptions());

}  // namespace flexdyn
