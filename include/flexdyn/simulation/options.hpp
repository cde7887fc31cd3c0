// The options of every simulation (simulation/simulate.hpp), for every model: one type, its
// defaults written here once (the Python class flexdyn.SimulationOptions binds this struct).
#pragma once
#include <functional>
#include <string>

#include <Eigen/Core>

#include "flexdyn/closed_chain/rigid_loop_data.hpp"

namespace flexdyn {

struct SimulationOptions {
  /// CVODE BDF (adaptive, variable order, Newton iteration), IDA BDF (the same system in residual
  /// form; the DAE path of rigid loops), RK4 (classical fixed step, cubic Hermite dense output),
  /// Newmark-beta (implicit fixed step on the second-order form; systems without quaternions),
  /// Erk (ARKODE's ERKStep: adaptive explicit embedded Runge-Kutta pairs, Dormand-Prince 5(4)
  /// unless `table` names another), Dirk (ARKODE's ARKStep, fully implicit: adaptive diagonally
  /// implicit Runge-Kutta, L-stable ESDIRK 4(3) unless `table` names another, on the same Newton
  /// systems as CVODE), Auto (the default: one of these chosen from the model's spectrum at the
  /// start and the tolerances, by the rule of docs/simulation.md; SimulationStats::method says
  /// which).
  enum class Method { Auto, CvodeBdf, IdaBdf, RK4, NewmarkBeta, Erk, Dirk, GeneralizedAlpha };
  /// The Newton matrix's Jacobian: forward-mode autodiff (Dual, compressed to the system's
  /// structure) or the solver's difference quotients.
  enum class Jacobian { Autodiff, FiniteDifference };
  /// ReducedBand (default): the position corrections are eliminated first (the system's
  /// second-order structure) and the rates' system, half the size, is kept in compact
  /// block-banded storage (one 7 x 7 block per joint and neighbour) and factored by block LU;
  /// models without that structure fall back to Dense (or Sparse for closed links). Band and
  /// Dense: SUNDIALS' direct solvers on the whole Newton system. Sparse: KLU (SuiteSparse) on the
  /// compressed-sparse-column Newton matrix, for graphs whose Jacobian is sparse but not narrowly
  /// banded (closed chains).
  enum class LinearSolver { ReducedBand, Band, Dense, Sparse };

  Method method = Method::Auto;
  double rtol = 1e-8;       ///< relative tolerance (CVODE, IDA, ARKODE)
  double atol = 1e-10;      ///< absolute tolerance of the positions (m, rad)
  double rate_atol = -1;    ///< absolute tolerance of the rates (m/s, rad/s); < 0: atol
  /// Per-component absolute tolerances on the model's configuration q and velocity v (sizes nq
  /// and nv; empty: atol and rate_atol for every entry). Deformations of 1e-6 m next to motor
  /// angles of 1 rad want their own: docs/simulation.md#tolerances.
  Eigen::VectorXd atol_q, atol_v;
  /// The accuracy as a tool-position tolerance (m; 0: off), CompliantModel and
  /// SmallDeformationModel: every position entry gets the absolute tolerance that moves
  /// `tool_frame` by this much (its lever arm at the start), every rate that tolerance times
  /// tool_rate_scale, and rtol becomes tool_tolerance / (the largest lever arm); atol,
  /// rate_atol, rtol, atol_q and atol_v are then ignored. docs/simulation.md#tolerances.
  double tool_tolerance = 0;
  std::string tool_frame;        ///< a body frame of the robot; empty: "tool" if it has one, else the last link's
  /// 1/s, rate tolerance = position tolerance x this (a rate error held this long moves the tool
  /// by the tolerance); 0: 1 / (the simulated span)
  double tool_rate_scale = 0;
  double step = 5e-5;       ///< fixed step of RK4 and Newmark-beta (s)
  double max_step = 0;      ///< largest adaptive step (0: unlimited)
  long max_steps = 500000;  ///< per output interval (CVODE, IDA, ARKODE) or in total (fixed step)
  int max_order = 0;        ///< CVODE: largest BDF order, 1..5 (0: 5); BDF is A-stable up to order 2
  bool stability_limit_detection = false;  ///< CVODE: BDF stability-limit detection (orders >= 3)
  /// ARKODE's Butcher table by name, e.g. "VERNER_8_5_6" (erk) or "SDIRK_5_3_4" (dirk), with or
  /// without the "ARKODE_" prefix; empty: DORMAND_PRINCE_7_4_5 (erk), ARK436L2SA_DIRK_6_3_4 (dirk).
  std::string table;
  Jacobian jacobian = Jacobian::Autodiff;
  LinearSolver linear_solver = LinearSolver::ReducedBand;
  bool backlash_events = false;  ///< record backlash contact and separation (compliant models)
  double newmark_beta = 0.25, newmark_gamma = 0.5;  ///< average acceleration
  /// generalized-alpha (Chung-Hulbert, in Arnold and Bruls' form for ODEs): the spectral radius of
  /// the step at infinite frequency, in [0, 1] (1: no dissipation, as the average acceleration;
  /// 0: the highest modes annihilated in one step); second order for every value
  double rho_infinity = 0.8;
  // rigid loops (RigidLoopModel)
  bool project = true;      ///< project q and v onto the constraints after every step (not with IDA)
  LoopOptions loop;         ///< assembly tolerances, and the Baumgarte terms of the constrained dynamics
  // contacts (ContactModel): loop.rank_tolerance and loop.baumgarte_alpha/beta apply to their rows too
  /// How a ContactModel's contacts act: Rigid (event-driven, contact/contact_modes.hpp) or
  /// Compliant (Hunt-Crossley springs and regularised friction, contact/compliant_contact.hpp).
  enum class ContactFormulation { Rigid, Compliant };
  ContactFormulation contact_model = ContactFormulation::Rigid;
  double contact_rest_speed = 1e-5;     ///< m/s: slower landings are plastic (ContactOptions::rest_speed)
  double contact_gap_tolerance = 1e-9;  ///< m: a point this close to its plane touches it
  // friction (DrivetrainModel; compliance/friction_law.hpp)
  /// How the static friction laws switch at zero speed: Events (stick/slip modes, the switches
  /// located by the integrator's root finding; an element sticks while the torque it must hold
  /// stays within its breakaway level) or Regularised (sgn w -> tanh(w / friction_epsilon), one
  /// smooth ODE). LuGre needs neither: its bristle state is smooth.
  enum class FrictionSwitch { Events, Regularised };
  FrictionSwitch friction_switch = FrictionSwitch::Events;
  double friction_epsilon = 1e-3;  ///< rad/s (m/s): the regularisation's velocity scale
  /// Called with the time of every output the integrator writes, in order (a progress display:
  /// Python's simulate(..., progress=True)). An exception it throws ends the simulation and
  /// reaches the caller unchanged. Empty: none.
  std::function<void(double t)> on_output;
};

/// "auto", "cvode" ("cvode_bdf", "bdf"), "ida", "rk4", "newmark" ("newmark_beta"),
/// "generalized_alpha" ("galpha"), "erk", "dirk";
/// ArgumentError otherwise.
SimulationOptions::Method simulation_method_from_string(const std::string& s);
/// "autodiff", "finite_difference".
SimulationOptions::Jacobian simulation_jacobian_from_string(const std::string& s);
/// "reduced_band", "band", "dense", "sparse".
SimulationOptions::LinearSolver simulation_linear_solver_from_string(const std::string& s);
/// "events", "regularised" ("regularized").
SimulationOptions::FrictionSwitch friction_switch_from_string(const std::string& s);
/// The names above, for printing.
const char* to_string(SimulationOptions::Method m);
const char* to_string(SimulationOptions::Jacobian j);
const char* to_string(SimulationOptions::LinearSolver s);
const char* to_string(SimulationOptions::FrictionSwitch s);

}  // namespace flexdyn
