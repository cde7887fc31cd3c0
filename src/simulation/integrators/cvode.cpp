// CVODE (SUNDIALS 6.4; the calls that changed in 7.x are isolated in sundials_support.hpp): BDF
// (variable order, capped by SimulationOptions::max_order, optional stability-limit detection),
// Newton iteration on the Newton systems of newton_system.hpp, root finding for events,
// projection onto the ODE's invariants. Every return code is checked.
#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>

#include <algorithm>
#include <sstream>

#include "newton_system.hpp"
#include "ode.hpp"
#include "sundials_support.hpp"

namespace flexdyn {
namespace detail {
namespace {

struct CvodeRun : SundialsRun {
  explicit CvodeRun(Ode& o) : SundialsRun(o, "CVODE") {}
  ~CvodeRun() override {
    if (mem) CVodeFree(&mem);
  }
  void* mem = nullptr;
};

std::string flag_name(int flag) { return sundials_flag_name(CVodeGetReturnFlagName, flag); }

void check(int flag, const char* call, CvodeRun& r) { r.check(flag, call, flag_name(flag)); }

int linsys_cb(sunrealtype t, N_Vector y, N_Vector, SUNMatrix, sunbooleantype jok, sunbooleantype* jcur,
              sunrealtype gamma, void* data, N_Vector, N_Vector, N_Vector) {
  return static_cast<SundialsRun*>(data)->block_linsys(t, y, jok, jcur, gamma);
}

}  // namespace

void integrate_cvode(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
                     const OutputFn& out, std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  CvodeRun r(ode);
  r.create_state(y0);
  r.mem = CVodeCreate(CV_BDF, r.ctx);
  if (!r.mem) throw SimulationError("CVODE: CVodeCreate failed");
  check(sundials_capture_errors(r.ctx, r.mem, CVodeSetErrHandlerFn, &r.message), "installing the error handler", r);
  check(CVodeInit(r.mem, sundials_rhs, t_out[0], r.y), "CVodeInit", r);
  check(CVodeSetUserData(r.mem, static_cast<SundialsRun*>(&r)), "CVodeSetUserData", r);
  check(r.set_tolerances(t_out, y0, opt, [&](N_Vector atol) { return CVodeSVtolerances(r.mem, opt.rtol, atol); }),
        "CVodeSVtolerances", r);
  check(CVodeSetMaxNumSteps(r.mem, opt.max_steps), "CVodeSetMaxNumSteps", r);
  if (opt.max_step > 0) check(CVodeSetMaxStep(r.mem, opt.max_step), "CVodeSetMaxStep", r);
  if (opt.max_order > 0) check(CVodeSetMaxOrd(r.mem, opt.max_order), "CVodeSetMaxOrd", r);
  if (opt.stability_limit_detection) check(CVodeSetStabLimDet(r.mem, SUNTRUE), "CVodeSetStabLimDet", r);
  r.create_newton_solver(opt);
  check(CVodeSetLinearSolver(r.mem, r.LS, r.A), "CVodeSetLinearSolver", r);
  if (r.uses_linsys()) check(CVodeSetLinSysFn(r.mem, linsys_cb), "CVodeSetLinSysFn", r);
  else if (opt.jacobian == SimulationOptions::Jacobian::Autodiff)
    check(CVodeSetJacFn(r.mem, sundials_jacobian), "CVodeSetJacFn", r);
  if (ode.has_projection()) {
    check(CVodeSetProjFn(r.mem, sundials_project), "CVodeSetProjFn", r);
    check(CVodeSetProjErrEst(r.mem, SUNFALSE), "CVodeSetProjErrEst", r);
  }
  const int nev = ode.num_events();
  if (ode.locates_events(opt)) check(CVodeRootInit(r.mem, nev, sundials_roots), "CVodeRootInit", r);
  std::vector<int> falling(static_cast<std::size_t>(std::max(nev, 1)), -1);  // a hybrid system stops where g falls through 0
  if (ode.locates_events(opt) && ode.stops_at_events())
    check(CVodeSetRootDirection(r.mem, falling.data()), "CVodeSetRootDirection", r);
  out(0, t_out[0], y0);
  check(CVodeSetStopTime(r.mem, t_out[t_out.size() - 1]), "CVodeSetStopTime", r);
  StepperCalls s;
  s.describe = "CVODE";
  s.one_step = [&](double t_end, double* t) { return CVode(r.mem, t_end, r.y, t, CV_ONE_STEP); };
  s.dky = [&](double t, N_Vector y) { return CVodeGetDky(r.mem, t, 0, y); };
  s.current_time = [&](double* t) { return CVodeGetCurrentTime(r.mem, t); };
  s.root_info = [&](int* found) { return CVodeGetRootInfo(r.mem, found); };
  s.flag_name = [](int flag) { return flag_name(flag); };
  s.root_return = CV_ROOT_RETURN;
  s.tstop_return = CV_TSTOP_RETURN;
  s.too_much_work = CV_TOO_MUCH_WORK;
  // CVODE projects every step itself; its interpolated outputs are not projected (as CV_NORMAL's)
  step_to_outputs(r, s, t_out, opt.max_steps, false, nev, out, events);
  long v = 0;
  CVodeGetNumSteps(r.mem, &v); stats.steps = v;
  CVodeGetNumRhsEvals(r.mem, &v); stats.rhs_evals = v;
  long lin_rhs = 0;
  CVodeGetNumLinRhsEvals(r.mem, &lin_rhs); stats.rhs_evals += lin_rhs;  // difference-quotient Jacobians
  CVodeGetNumJacEvals(r.mem, &v); stats.jacobian_evals = v;
  CVodeGetNumLinSolvSetups(r.mem, &v); stats.linear_setups = v;
  CVodeGetNumErrTestFails(r.mem, &v); stats.error_test_failures = v;
  CVodeGetNumNonlinSolvIters(r.mem, &v); stats.nonlinear_iterations = v;
  CVodeGetNumNonlinSolvConvFails(r.mem, &v); stats.nonlinear_convergence_failures = v;
}

}  // namespace detail
}  // namespace flexdyn
