// Time integration of the small-deformation compliant arm (SPEC §1.3-1.4):
// one simulate() over interchangeable integrators.
//   CVODE BDF   adaptive, variable order, Newton iteration; the Jacobian from the
//               autodiff scalar (Dual, compressed to the chain's block band: O(n) sweeps)
//               or CVODE's difference quotients; the Newton systems reduced to the rates (the
//               positions' rows are [I, -gamma I]) and solved by block-banded LU, or band / dense
//               as they are.
//   IDA BDF     the same system in residual form y' - f(t, y) = 0 (the DAE path for closed chains
//               and contacts), Jacobian c_j I - df/dy from the same autodiff band, band/dense solver.
//   RK4         classical fixed step (the seed's 0.05 ms), cubic Hermite dense output.
//   Newmark-beta  implicit fixed step on the second-order form (average acceleration,
//               beta = 1/4, gamma = 1/2), Newton on the accelerations.
// Two problems: forward dynamics under a Controller (seed ch. 8), and the
// prescribed-motion problem of seed ch. 7 (the motors follow a Trajectory exactly,
// the deformations are integrated, and the inverse dynamics gives the torques).
// Events: backlash contact (delta_z^2 = b^2) of every gear joint with a clearance.
#pragma once
#include <string>
#include <vector>

#include "flexdyn/exception.hpp"
#include "flexdyn/small_deformation/model.hpp"
#include "flexdyn/simulation/controller.hpp"
#include "flexdyn/simulation/trajectory.hpp"

namespace flexdyn {

/// Raised when an integration fails: the message carries the time, a state summary and the
/// integrator's own message (SUNDIALS return code and text).
class SimulationError : public Error {
 public:
  using Error::Error;
};

struct SimulationOptions {
  enum class Method { CvodeBdf, IdaBdf, RK4, NewmarkBeta };
  enum class Jacobian { Autodiff, FiniteDifference };
  /// Band and Dense: SUNDIALS' direct solvers on the whole Newton system; ReducedBand (default):
  /// the position corrections are eliminated first (the system's second-order structure), and the
  /// rates' system, half the size, is kept in compact block-banded storage (one 7 x 7 block per
  /// joint and neighbour) and factored by block LU; CVODE keeps no band copy of its own (with
  /// difference-quotient Jacobians the reduced system goes to SUNDIALS' band solver). Sparse:
  /// KLU (SuiteSparse) on the compressed-sparse-column Newton matrix (CVODE; autodiff Jacobian),
  /// for graphs whose Jacobian is sparse but not narrowly banded (closed chains).
  enum class LinearSolver { ReducedBand, Band, Dense, Sparse };
  Method method = Method::CvodeBdf;
  double rtol = 1e-8;    ///< CVODE relative tolerance
  double atol = 1e-10;   ///< CVODE absolute tolerance of the positions (m, rad)
  double rate_atol = -1; ///< CVODE absolute tolerance of the rates (m/s, rad/s); < 0: atol
  double step = 5e-5;    ///< RK4 and Newmark-beta step (s)
  double max_step = 0;   ///< CVODE largest step (0: unlimited)
  long max_steps = 500000;  ///< per output interval (CVODE) or in total (fixed step)
  Jacobian jacobian = Jacobian::Autodiff;
  LinearSolver linear_solver = LinearSolver::ReducedBand;
  bool backlash_events = false;
  double newmark_beta = 0.25, newmark_gamma = 0.5;
};

SimulationOptions::Method simulation_method_from_string(const std::string& s);

struct SimulationStats {
  long steps = 0, rhs_evals = 0, jacobian_evals = 0, linear_setups = 0;
  long error_test_failures = 0, nonlinear_iterations = 0, nonlinear_convergence_failures = 0;
  double wall_time = 0;  ///< seconds
};

struct BacklashEvent {
  double t = 0;
  int joint = 0;             ///< 1..n
  bool contact = false;      ///< true: the teeth meet (|delta_z| reaches b); false: they separate
};

struct SimulationResult {
  Eigen::VectorXd t;                 ///< output times
  Eigen::MatrixXd x, xd, u;          ///< one row per output time (state, rate, motor inputs)
  std::vector<BacklashEvent> events;
  SimulationStats stats;
};

/// Forward dynamics under `controller` from (x0, xd0) at t_out[0], outputs at every t_out.
SimulationResult simulate(const SmallDeformationModel& sm, const Eigen::VectorXd& x0, const Eigen::VectorXd& xd0,
                          const Eigen::VectorXd& t_out, Controller& controller,
                          const SimulationOptions& options = SimulationOptions());

/// Seed ch. 7: the motor-side angles follow `motion` exactly (gear and direct drive), the
/// deformations move under the springs; u holds the motor inputs that make them follow.
/// x0, xd0: the deformation state (their q entries are overwritten by the trajectory).
SimulationResult simulate_prescribed(const SmallDeformationModel& sm, const Trajectory& motion,
                                     const Eigen::VectorXd& x0, const Eigen::VectorXd& xd0,
                                     const Eigen::VectorXd& t_out,
                                     const SimulationOptions& options = SimulationOptions());

}  // namespace flexdyn
