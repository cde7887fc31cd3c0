// CVODE (SUNDIALS 6.4; the calls that changed in 7.x are isolated below): BDF,
// Newton iteration, band or dense direct linear solver, the Jacobian from the
// ODE's autodiff band or CVODE's difference quotients, root finding for events.
// The SUNDIALS objects are owned by an RAII holder; every return code is checked.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <exception>
#include <sstream>

#include "ode.hpp"

namespace flexdyn {
namespace detail {
namespace {

struct CvodeRun {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  Ode* ode = nullptr;
  bool band = true;
  std::string message;          ///< the last message of SUNDIALS' error handler
  std::exception_ptr failure;   ///< an exception thrown inside a callback
  Eigen::VectorXd ybuf, fbuf;

  ~CvodeRun() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (mem) CVodeFree(&mem);
    if (ctx) SUNContext_Free(&ctx);
  }
};

// --- version-specific calls -------------------------------------------------------------------
#if SUNDIALS_VERSION_MAJOR >= 7
void create_context(CvodeRun& r) { SUNContext_Create(SUN_COMM_NULL, &r.ctx); }
int error_handler_install(CvodeRun& r) {
  return SUNContext_PushErrHandler(
      r.ctx,
      [](int, const char* func, const char*, const char* msg, SUNErrCode, void* data, SUNContext) {
        static_cast<CvodeRun*>(data)->message = std::string(func) + ": " + msg;
      },
      &r);
}
#else
void create_context(CvodeRun& r) { SUNContext_Create(nullptr, &r.ctx); }
int error_handler_install(CvodeRun& r) {
  return CVodeSetErrHandlerFn(
      r.mem,
      [](int, const char* module, const char* function, char* msg, void* data) {
        static_cast<CvodeRun*>(data)->message = std::string(module) + "/" + function + ": " + msg;
      },
      &r);
}
#endif

void check(int flag, const char* call, CvodeRun& r) {
  if (flag >= 0) return;
  std::ostringstream os;
  os << "CVODE: " << call << " failed with " << CVodeGetReturnFlagName(flag) << " (" << flag << ")";
  if (!r.message.empty()) os << ": " << r.message;
  throw SimulationError(os.str());
}

Eigen::Map<Eigen::VectorXd> view(N_Vector v) { return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))}; }

int rhs_cb(realtype t, N_Vector y, N_Vector ydot, void* data) {
  auto& r = *static_cast<CvodeRun*>(data);
  try {
    r.ybuf = view(y);
    r.ode->rhs(t, r.ybuf, r.fbuf);
    view(ydot) = r.fbuf;
    return 0;
  } catch (...) {
    r.failure = std::current_exception();
    return -1;
  }
}

int jac_cb(realtype t, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
  auto& r = *static_cast<CvodeRun*>(data);
  try {
    SUNMatZero(J);
    r.ybuf = view(y);
    if (r.band)
      r.ode->band_jacobian(t, r.ybuf, [&](int i, int j, double v) { SM_ELEMENT_B(J, i, j) = v; });
    else
      r.ode->band_jacobian(t, r.ybuf, [&](int i, int j, double v) { SM_ELEMENT_D(J, i, j) = v; });
    return 0;
  } catch (...) {
    r.failure = std::current_exception();
    return -1;
  }
}

int root_cb(realtype t, N_Vector y, realtype* g, void* data) {
  auto& r = *static_cast<CvodeRun*>(data);
  r.ybuf = view(y);
  r.ode->events(t, r.ybuf, g);
  return 0;
}

}  // namespace

void integrate_cvode(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
                     const OutputFn& out, std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  CvodeRun r;
  r.ode = &ode;
  r.band = opt.linear_solver == SimulationOptions::LinearSolver::Band;
  const sunindextype N = ode.size();
  create_context(r);
  if (!r.ctx) throw SimulationError("CVODE: SUNContext_Create failed");
  r.y = N_VNew_Serial(N, r.ctx);
  if (!r.y) throw SimulationError("CVODE: N_VNew_Serial failed");
  view(r.y) = y0;
  r.mem = CVodeCreate(CV_BDF, r.ctx);
  if (!r.mem) throw SimulationError("CVODE: CVodeCreate failed");
  check(error_handler_install(r), "installing the error handler", r);
  check(CVodeInit(r.mem, rhs_cb, t_out[0], r.y), "CVodeInit", r);
  check(CVodeSetUserData(r.mem, &r), "CVodeSetUserData", r);
  check(CVodeSStolerances(r.mem, opt.rtol, opt.atol), "CVodeSStolerances", r);
  check(CVodeSetMaxNumSteps(r.mem, opt.max_steps), "CVodeSetMaxNumSteps", r);
  if (opt.max_step > 0) check(CVodeSetMaxStep(r.mem, opt.max_step), "CVodeSetMaxStep", r);
  const sunindextype bw = ode.bandwidth();
  r.A = r.band ? SUNBandMatrix(N, bw, bw, r.ctx) : SUNDenseMatrix(N, N, r.ctx);
  if (!r.A) throw SimulationError("CVODE: could not create the Jacobian matrix");
  r.LS = r.band ? SUNLinSol_Band(r.y, r.A, r.ctx) : SUNLinSol_Dense(r.y, r.A, r.ctx);
  if (!r.LS) throw SimulationError("CVODE: could not create the linear solver");
  check(CVodeSetLinearSolver(r.mem, r.LS, r.A), "CVodeSetLinearSolver", r);
  if (opt.jacobian == SimulationOptions::Jacobian::Autodiff) check(CVodeSetJacFn(r.mem, jac_cb), "CVodeSetJacFn", r);
  const int nev = ode.num_events();
  if (nev > 0 && opt.backlash_events) check(CVodeRootInit(r.mem, nev, root_cb), "CVodeRootInit", r);
  out(0, t_out[0], y0);
  std::vector<int> found(static_cast<std::size_t>(std::max(nev, 1)));
  for (Eigen::Index k = 1; k < t_out.size(); ++k) {
    realtype t = t_out[k - 1];
    while (true) {
      const int flag = CVode(r.mem, t_out[k], r.y, &t, CV_NORMAL);
      if (r.failure) std::rethrow_exception(r.failure);
      if (flag < 0) {
        std::ostringstream os;
        os << "CVODE failed at " << state_summary(t, view(r.y)) << " with " << CVodeGetReturnFlagName(flag) << " ("
           << flag << ")";
        if (!r.message.empty()) os << ": " << r.message;
        throw SimulationError(os.str());
      }
      if (flag == CV_ROOT_RETURN) {
        check(CVodeGetRootInfo(r.mem, found.data()), "CVodeGetRootInfo", r);
        for (int e = 0; e < nev; ++e)
          if (found[static_cast<std::size_t>(e)] != 0)
            events.emplace_back(t, found[static_cast<std::size_t>(e)] > 0 ? e + 1 : -(e + 1));
        continue;
      }
      break;
    }
    out(static_cast<int>(k), t, view(r.y));
  }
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
