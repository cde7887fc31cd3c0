// What every simulation returns (simulation/simulate.hpp), for every model: the model's own
// configuration q, velocity v and motor inputs u at each output time, the events met on the way,
// and the integrator's statistics. For the small-deformation model q and v are its state x and
// rate xd; for the closed-link model, the vectors of closed_chain/closed_link_data.hpp.
#pragma once
#include <string>
#include <vector>

#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

struct SimulationStats {
  long steps = 0, rhs_evals = 0, jacobian_evals = 0, linear_setups = 0;
  long error_test_failures = 0, nonlinear_iterations = 0, nonlinear_convergence_failures = 0;
  double wall_time = 0;  ///< seconds, the integrator's own
  /// The integrator that ran, as options.method names it ("cvode", "erk", ...; what "auto" chose),
  /// with ARKODE's table, e.g. "dirk ARK436L2SA_DIRK_6_3_4".
  std::string method;
  /// Why "auto" chose it ("" for an explicit choice): the spectrum and the rule it applied.
  std::string method_reason;
  /// "auto" only: the spectral radius (1/s) of df/dy at the start and the damping ratio of its
  /// dominant mode (0: undamped oscillation, 1: real, decaying), as estimated.
  double spectral_radius = 0, damping_ratio = 0;
};

/// A change the integrator located by root finding.
struct SimulationEvent {
  enum class Kind { BacklashContact, BacklashSeparation };
  double t = 0;
  Kind kind = Kind::BacklashContact;
  int joint = 0;             ///< the model's joint index (rigid-robot joint: 1..njoints-1)
  std::string joint_name;
  bool contact() const { return kind == Kind::BacklashContact; }  ///< the teeth meet (|delta_z| reaches b)
};

const char* to_string(SimulationEvent::Kind k);  ///< "backlash_contact", "backlash_separation"

struct SimulationResult {
  Eigen::VectorXd t;         ///< output times
  Eigen::MatrixXd q, v, u;   ///< one row per output time
  std::vector<SimulationEvent> events;
  SimulationStats stats;
};

}  // namespace flexdyn
