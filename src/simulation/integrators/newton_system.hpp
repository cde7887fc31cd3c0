// Internal: what SUNDIALS' implicit integrators (CVODE's BDF, ARKODE's DIRK and IMEX methods)
// share: the run's SUNDIALS objects and buffers, the Newton system I - gamma J of an Ode built
// by the solver its options ask for (the reduced block-banded system, the reduced band
// (Schur) system, SUNDIALS' band, dense or KLU solvers), and the callbacks that evaluate the
// Ode for them. Each integrator adds its own memory and the calls that differ. Not installed.
#pragma once
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "ode.hpp"

namespace flexdyn {
namespace detail {

struct BlockNewton;

/// The SUNDIALS objects of one integration (freed in reverse order) and what its callbacks need.
struct SundialsRun {
  explicit SundialsRun(Ode& ode, const char* integrator);
  virtual ~SundialsRun();
  SundialsRun(const SundialsRun&) = delete;
  SundialsRun& operator=(const SundialsRun&) = delete;

  Ode* ode;
  const char* integrator;       ///< "CVODE", "ARKODE": names the integrator in messages
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  bool band = true, sparse = false;
  std::unique_ptr<BlockNewton> block;  ///< the block-banded reduced Newton system, if used
  std::vector<std::tuple<int, int, double>> triplets;  ///< sparse Jacobian entries (row, col, value)
  std::vector<sunindextype> pattern_ptr, pattern_idx;  ///< the CSC pattern KLU last analysed
  std::string message;          ///< the last message of SUNDIALS' error handler
  std::exception_ptr failure;   ///< an exception thrown inside a callback
  Eigen::VectorXd ybuf, fbuf;

  /// Creates ctx and y = y0 (SimulationError when SUNDIALS cannot allocate them).
  void create_state(const Eigen::VectorXd& y0);
  /// Creates A and LS for the Newton systems opt.linear_solver asks for (falling back as
  /// SimulationOptions::LinearSolver documents). uses_linsys(): the integrator must install
  /// block_linsys through its own setter; otherwise, with the autodiff Jacobian, jacobian().
  void create_newton_solver(const SimulationOptions& opt);
  bool uses_linsys() const { return static_cast<bool>(block); }

  /// Hands the integrator its absolute tolerances (absolute_tolerances(ode, opt), checked against
  /// the rates at the start by check_rate_scale) through `set` (CVodeSVtolerances, ...), which
  /// keeps its own copy; returns set's flag.
  int set_tolerances(const Eigen::VectorXd& t_out, const Eigen::VectorXd& y0, const SimulationOptions& opt,
                     const std::function<int(N_Vector abstol)>& set);

  /// The callbacks' bodies (SUNDIALS' conventions: 0 success, -1 unrecoverable, the exception
  /// kept in `failure`).
  int rhs(double t, N_Vector y, N_Vector ydot);
  int jacobian(double t, N_Vector y, SUNMatrix J);
  int project(double t, N_Vector y, N_Vector corr);
  int roots(double t, N_Vector y, double* g);
  /// J (unless jok: the solver may reuse it) and S = I - gamma J, reduced and block-banded.
  int block_linsys(double t, N_Vector y, int jok, int* jcur, double gamma);

  /// SimulationError "<integrator>: <call> failed with <name> (<flag>): <message>" when flag < 0.
  void check(int flag, const char* call, const std::string& flag_name) const;

 private:
  void fill_sparse(SUNMatrix J);
};

Eigen::Map<Eigen::VectorXd> view(N_Vector v);

/// The plain callbacks over a SundialsRun passed as user data.
int sundials_rhs(double t, N_Vector y, N_Vector ydot, void* run);
int sundials_jacobian(double t, N_Vector y, N_Vector fy, SUNMatrix J, void* run, N_Vector, N_Vector, N_Vector);
int sundials_roots(double t, N_Vector y, double* g, void* run);

/// Projection of the state onto the ODE's invariants: "corr = P(y) - y".
int sundials_project(double t, N_Vector y, N_Vector corr, double, N_Vector, void* run);

/// What the shared output loop needs of one solver (CVODE, ARKODE's ERKStep or ARKStep); each
/// returns the solver's flag.
struct StepperCalls {
  std::string describe;                                  ///< "CVODE", "ARKODE (erk ...)": in messages
  std::function<int(double t_end, double* t)> one_step;  ///< one step towards t_end (the stop time)
  std::function<int(double t, N_Vector y)> dky;          ///< the solver's interpolant in the last step
  std::function<int(double* t)> current_time;            ///< the time the last step reached
  std::function<int(int* found)> root_info;
  std::function<std::string(int flag)> flag_name;
  int root_return = 0, tstop_return = 0, too_much_work = 0;
};

/// The output loop of the one-step solvers (the stop time at t_out's end already set): steps one
/// at a time and interpolates every output time the step passed (the dense output ARK_NORMAL /
/// CV_NORMAL would give, without their per-output call overhead of 2-4 us, most of a run's cost at
/// 1 ms outputs); records roots; the last output is the state at the stop time. max_steps counts
/// per output interval, as the NORMAL modes do; `project_outputs` projects what is output.
void step_to_outputs(SundialsRun& r, const StepperCalls& s, const Eigen::VectorXd& t_out, long max_steps,
                     bool project_outputs, int nev, const OutputFn& out, std::vector<std::pair<double, int>>& events);

}  // namespace detail
}  // namespace flexdyn
