// Time integration of the exact (finite-rotation) compliant arm (model/compliant_model.hpp):
// the state is the augmented tree's (q, v) — every compliant link a free flyer relative to its
// joint frame, every gear rotor a revolute joint — and its rate is (configuration_rate(q, v),
// compliant_forward_dynamics(q, v, u)). The controllers of simulate() are reused: they see the
// small-deformation state of the exact one (exact_to_small_state), so the same PDController or
// Python callable drives either model.
//   CVODE BDF   dense Newton systems; the Jacobian by forward-mode autodiff, one sweep per state
//               entry (the articulated-body accelerations couple every joint), with the motor
//               inputs held fixed; quaternions projected back to unit norm after every step.
//   RK4         fixed step, quaternions normalised after every step.
// Events: backlash contact and separation of every gear joint with a clearance (options.backlash_events).
// Newmark-beta and IDA need a second-order system without projection; they raise ArgumentError.
// The dense Jacobian makes a step cost O(n^2) sweeps' worth: meant for arms, not long chains
// (simulate() on the small-deformation model is O(n) per step).
#pragma once
#include "flexdyn/simulation/simulate.hpp"

namespace flexdyn {

struct ExactSimulationResult {
  Eigen::VectorXd t;        ///< output times
  Eigen::MatrixXd q, v, u;  ///< one row per output time: augmented configuration, velocity, motor inputs
  std::vector<BacklashEvent> events;  ///< with options.backlash_events (delta_z = log R_D about the axis)
  SimulationStats stats;
};

/// Forward dynamics of sm.compliant (the exact model) under `controller` from (q0, v0), the
/// augmented tree's configuration and velocity at t_out[0], outputs at every t_out.
ExactSimulationResult simulate_exact(const SmallDeformationModel& sm, const Eigen::VectorXd& q0,
                                     const Eigen::VectorXd& v0, const Eigen::VectorXd& t_out, Controller& controller,
                                     const SimulationOptions& options = SimulationOptions());

}  // namespace flexdyn
