// ARKODE (SUNDIALS 6.4's ARKODE 5.4): adaptive Runge-Kutta methods behind simulate().
//   erk   ERKStep, explicit embedded pairs (Dormand-Prince 5(4) by default, any of ARKODE's ERK
//         tables by name): no Jacobian, no linear algebra; its step is bounded by the stability
//         region where the model is stiff.
//   dirk  ARKStep with the implicit part only: diagonally implicit Runge-Kutta (the L-stable
//         ESDIRK ARK4(3)6L[2]SA by default, any DIRK table by name), each stage solved by Newton
//         iteration on the same Newton systems as CVODE (newton_system.hpp: the reduced
//         block-banded system, its band and dense fallbacks, KLU) with the autodiff Jacobian.
// Both: per-component absolute tolerances, dense output (ARKODE's Hermite interpolant) at every
// output time, root finding for events, every return code checked. ARKODE 5.4 has no projection:
// systems whose invariants only keep quaternions at unit norm (Ode::projection_optional) are
// integrated unprojected and projected at the outputs; others (rigid loops) are refused.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_dirk.h>
#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>

#include <algorithm>
#include <utility>
#include <sstream>

#include "newton_system.hpp"
#include "serial_vector_ops.hpp"
#include "ode.hpp"
#include "sundials_support.hpp"

namespace flexdyn {
namespace detail {
namespace {

constexpr const char* kDefaultErk = "DORMAND_PRINCE_7_4_5";
constexpr const char* kDefaultDirk = "ARK436L2SA_DIRK_6_3_4";

struct ArkodeRun : SundialsRun {
  ArkodeRun(Ode& o, bool explicit_method) : SundialsRun(o, "ARKODE"), erk(explicit_method) {}
  ~ArkodeRun() override {
    if (mem) erk ? ERKStepFree(&mem) : ARKStepFree(&mem);
  }
  bool erk;
  void* mem = nullptr;
};

std::string flag_name(const ArkodeRun& r, int flag) {
  return r.erk ? sundials_flag_name(ERKStepGetReturnFlagName, flag) : sundials_flag_name(ARKStepGetReturnFlagName, flag);
}

void check(int flag, const char* call, const ArkodeRun& r) { r.check(flag, call, flag_name(r, flag)); }

int linsys_cb(sunrealtype t, N_Vector y, N_Vector, SUNMatrix, SUNMatrix, sunbooleantype jok, sunbooleantype* jcur,
              sunrealtype gamma, void* data, N_Vector, N_Vector, N_Vector) {
  return static_cast<SundialsRun*>(data)->block_linsys(t, y, jok, jcur, gamma);
}

/// ARKODE 5.4's built-in tables by name (looked up here: ARKODE's own lookup prints to stderr).
#define FLEXDYN_TABLE(name) {#name, ARKODE_##name}
const std::pair<const char*, ARKODE_ERKTableID> kErkTables[] = {
    FLEXDYN_TABLE(HEUN_EULER_2_1_2),      FLEXDYN_TABLE(BOGACKI_SHAMPINE_4_2_3), FLEXDYN_TABLE(ARK324L2SA_ERK_4_2_3),
    FLEXDYN_TABLE(ZONNEVELD_5_3_4),       FLEXDYN_TABLE(ARK436L2SA_ERK_6_3_4),   FLEXDYN_TABLE(SAYFY_ABURUB_6_3_4),
    FLEXDYN_TABLE(CASH_KARP_6_4_5),       FLEXDYN_TABLE(FEHLBERG_6_4_5),         FLEXDYN_TABLE(DORMAND_PRINCE_7_4_5),
    FLEXDYN_TABLE(ARK548L2SA_ERK_8_4_5),  FLEXDYN_TABLE(VERNER_8_5_6),           FLEXDYN_TABLE(FEHLBERG_13_7_8),
    FLEXDYN_TABLE(ARK437L2SA_ERK_7_3_4),  FLEXDYN_TABLE(ARK548L2SAb_ERK_8_4_5)};
const std::pair<const char*, ARKODE_DIRKTableID> kDirkTables[] = {
    FLEXDYN_TABLE(SDIRK_2_1_2),          FLEXDYN_TABLE(BILLINGTON_3_3_2),      FLEXDYN_TABLE(TRBDF2_3_3_2),
    FLEXDYN_TABLE(KVAERNO_4_2_3),        FLEXDYN_TABLE(ARK324L2SA_DIRK_4_2_3), FLEXDYN_TABLE(CASH_5_2_4),
    FLEXDYN_TABLE(CASH_5_3_4),           FLEXDYN_TABLE(SDIRK_5_3_4),           FLEXDYN_TABLE(KVAERNO_5_3_4),
    FLEXDYN_TABLE(ARK436L2SA_DIRK_6_3_4), FLEXDYN_TABLE(KVAERNO_7_4_5),        FLEXDYN_TABLE(ARK548L2SA_DIRK_8_4_5),
    FLEXDYN_TABLE(ARK437L2SA_DIRK_7_3_4), FLEXDYN_TABLE(ARK548L2SAb_DIRK_8_4_5), FLEXDYN_TABLE(ESDIRK324L2SA_4_2_3),
    FLEXDYN_TABLE(ESDIRK325L2SA_5_2_3),  FLEXDYN_TABLE(ESDIRK32I5L2SA_5_2_3), FLEXDYN_TABLE(ESDIRK436L2SA_6_3_4),
    FLEXDYN_TABLE(ESDIRK43I6L2SA_6_3_4), FLEXDYN_TABLE(QESDIRK436L2SA_6_3_4), FLEXDYN_TABLE(ESDIRK437L2SA_7_3_4),
    FLEXDYN_TABLE(ESDIRK547L2SA_7_4_5),  FLEXDYN_TABLE(ESDIRK547L2SA2_7_4_5)};
#undef FLEXDYN_TABLE

/// A table's name without ARKODE's "ARKODE_" prefix; empty: the method's default.
std::string short_table_name(const std::string& name, bool erk) {
  if (name.empty()) return erk ? kDefaultErk : kDefaultDirk;
  return name.rfind("ARKODE_", 0) == 0 ? name.substr(7) : name;
}

template <typename Tables>
std::string names_of(const Tables& tables) {
  std::string s;
  for (const auto& t : tables) s += (s.empty() ? "" : ", ") + std::string(t.first);
  return s;
}

/// The table `name` (opt.table) of the kind `erk` asks for; ArgumentError listing the valid ones.
ARKodeButcherTable load_table(const std::string& name, bool erk) {
  const std::string key = short_table_name(name, erk);
  if (erk) {
    for (const auto& t : kErkTables)
      if (key == t.first) return ARKodeButcherTable_LoadERK(t.second);
  } else {
    for (const auto& t : kDirkTables)
      if (key == t.first) return ARKodeButcherTable_LoadDIRK(t.second);
  }
  throw ArgumentError(std::string("unknown ARKODE ") + (erk ? "explicit (erk)" : "implicit (dirk)") + " table '" +
                      name + "'; the embedded " + (erk ? "explicit" : "implicit") + " tables are " +
                      (erk ? names_of(kErkTables) : names_of(kDirkTables)));
}

void set_table(ArkodeRun& r, const SimulationOptions& opt) {
  ARKodeButcherTable B = load_table(opt.table, r.erk);
  if (!B) throw SimulationError("ARKODE: could not load the table " + short_table_name(opt.table, r.erk));
  const bool embedded = B->d != nullptr;
  const int q = B->q, p = B->p;
  const int flag = !embedded ? -1 : r.erk ? ERKStepSetTable(r.mem, B) : ARKStepSetTables(r.mem, q, p, B, nullptr);
  ARKodeButcherTable_Free(B);
  if (!embedded)
    throw ArgumentError("ARKODE table '" + opt.table + "' has no embedding: adaptive steps need an embedded pair");
  check(flag, r.erk ? "ERKStepSetTable" : "ARKStepSetTables", r);
}

}  // namespace

std::string arkode_table_name(const SimulationOptions& opt) {
  return short_table_name(opt.table, opt.method == SimulationOptions::Method::Erk);
}

void integrate_arkode(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
                      const OutputFn& out, std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  const bool erk = opt.method == SimulationOptions::Method::Erk;
  if (ode.has_projection() && !ode.projection_optional())
    throw ArgumentError(std::string("ARKODE (") + (erk ? "erk" : "dirk") +
                        ") cannot project this system back onto its constraints (closed loops); use cvode or rk4");
  ArkodeRun r(ode, erk);
  r.create_state(y0);
  r.mem = erk ? ERKStepCreate(sundials_rhs, t_out[0], r.y, r.ctx)
              : ARKStepCreate(nullptr, sundials_rhs, t_out[0], r.y, r.ctx);
  if (!r.mem) throw SimulationError(erk ? "ARKODE: ERKStepCreate failed" : "ARKODE: ARKStepCreate failed");
  check(erk ? sundials_capture_errors(r.ctx, r.mem, ERKStepSetErrHandlerFn, &r.message)
            : sundials_capture_errors(r.ctx, r.mem, ARKStepSetErrHandlerFn, &r.message),
        "installing the error handler", r);
  void* user = static_cast<SundialsRun*>(&r);
  check(erk ? ERKStepSetUserData(r.mem, user) : ARKStepSetUserData(r.mem, user), "SetUserData", r);
  set_table(r, opt);
  check(r.set_tolerances(t_out, y0, opt, [&](N_Vector atol) {
          return erk ? ERKStepSVtolerances(r.mem, opt.rtol, atol) : ARKStepSVtolerances(r.mem, opt.rtol, atol);
        }), "SVtolerances", r);
  check(erk ? ERKStepSetMaxNumSteps(r.mem, opt.max_steps) : ARKStepSetMaxNumSteps(r.mem, opt.max_steps),
        "SetMaxNumSteps", r);
  if (opt.max_step > 0)
    check(erk ? ERKStepSetMaxStep(r.mem, opt.max_step) : ARKStepSetMaxStep(r.mem, opt.max_step), "SetMaxStep", r);
  if (!erk) {
    r.create_newton_solver(opt);
    check(ARKStepSetLinearSolver(r.mem, r.LS, r.A), "ARKStepSetLinearSolver", r);
    // the maximum-order predictor: the stage guesses from the last step's interpolant (the
    // default trivial predictor needs ~2x the Newton iterations on the compliant arms, and its
    // convergence failures force new Jacobians: docs/benchmarks.md)
    check(ARKStepSetPredictorMethod(r.mem, 1), "ARKStepSetPredictorMethod", r);
    if (r.uses_linsys()) check(ARKStepSetLinSysFn(r.mem, linsys_cb), "ARKStepSetLinSysFn", r);
    else if (opt.jacobian == SimulationOptions::Jacobian::Autodiff)
      check(ARKStepSetJacFn(r.mem, sundials_jacobian), "ARKStepSetJacFn", r);
  }
  const int nev = ode.num_events();
  if (ode.locates_events(opt))
    check(erk ? ERKStepRootInit(r.mem, nev, sundials_roots) : ARKStepRootInit(r.mem, nev, sundials_roots),
          "RootInit", r);
  std::vector<int> falling(static_cast<std::size_t>(std::max(nev, 1)), -1);  // a hybrid system stops where g falls through 0
  if (ode.locates_events(opt) && ode.stops_at_events())
    check(erk ? ERKStepSetRootDirection(r.mem, falling.data()) : ARKStepSetRootDirection(r.mem, falling.data()),
          "SetRootDirection", r);
  out(0, t_out[0], y0);
  check(erk ? ERKStepSetStopTime(r.mem, t_out[t_out.size() - 1]) : ARKStepSetStopTime(r.mem, t_out[t_out.size() - 1]),
        "SetStopTime", r);
  StepperCalls s;
  s.describe = std::string("ARKODE (") + (erk ? "erk " : "dirk ") + arkode_table_name(opt) + ")";
  s.one_step = [&](double t_end, double* t) {
    return erk ? ERKStepEvolve(r.mem, t_end, r.y, t, ARK_ONE_STEP) : ARKStepEvolve(r.mem, t_end, r.y, t, ARK_ONE_STEP);
  };
  s.dky = [&](double t, N_Vector y) { return erk ? ERKStepGetDky(r.mem, t, 0, y) : ARKStepGetDky(r.mem, t, 0, y); };
  s.current_time = [&](double* t) { return erk ? ERKStepGetCurrentTime(r.mem, t) : ARKStepGetCurrentTime(r.mem, t); };
  s.root_info = [&](int* found) { return erk ? ERKStepGetRootInfo(r.mem, found) : ARKStepGetRootInfo(r.mem, found); };
  s.flag_name = [&](int flag) { return flag_name(r, flag); };
  s.root_return = ARK_ROOT_RETURN;
  s.tstop_return = ARK_TSTOP_RETURN;
  s.too_much_work = ARK_TOO_MUCH_WORK;
  step_to_outputs(r, s, t_out, opt.max_steps, ode.has_projection(), nev, out, events);
  long v = 0;
  if (erk) {
    ERKStepGetNumSteps(r.mem, &v); stats.steps = v;
    ERKStepGetNumRhsEvals(r.mem, &v); stats.rhs_evals = v;
    ERKStepGetNumErrTestFails(r.mem, &v); stats.error_test_failures = v;
    return;
  }
  long fe = 0, fi = 0, lin_rhs = 0;
  ARKStepGetNumSteps(r.mem, &v); stats.steps = v;
  ARKStepGetNumRhsEvals(r.mem, &fe, &fi);
  ARKStepGetNumLinRhsEvals(r.mem, &lin_rhs);
  stats.rhs_evals = fe + fi + lin_rhs;  // lin_rhs: difference-quotient Jacobians
  ARKStepGetNumJacEvals(r.mem, &v); stats.jacobian_evals = v;
  ARKStepGetNumLinSolvSetups(r.mem, &v); stats.linear_setups = v;
  ARKStepGetNumErrTestFails(r.mem, &v); stats.error_test_failures = v;
  ARKStepGetNumNonlinSolvIters(r.mem, &v); stats.nonlinear_iterations = v;
  ARKStepGetNumNonlinSolvConvFails(r.mem, &v); stats.nonlinear_convergence_failures = v;
}

}  // namespace detail
}  // namespace flexdyn
