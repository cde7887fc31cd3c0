// IDA (SUNDIALS 6.4) on an implicit system F(t, y, y') = 0 (Dae): BDF with Newton iteration, the
// Jacobian dF/dy + c_j dF/dy' from the system or IDA's difference quotients, band or dense
// direct solver, algebraic variables left out of the error test, root finding for events.
// Explicit ODEs enter as F = y' - f(t, y) with the Jacobian c_j I - df/dy from the ODE's
// autodiff band (the same trajectories as CVODE); the rigid-loop DAE (index-2 stabilized,
// simulation/simulate.hpp, closed_chain/) is the closed-chain formulation.
#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>

#include "ode.hpp"
#include "serial_vector_ops.hpp"
#include "sundials_support.hpp"

namespace flexdyn {
namespace detail {
namespace {

struct IdaRun {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr, yp = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  Dae* dae = nullptr;
  bool band = true;
  std::string message;
  std::exception_ptr failure;
  Eigen::VectorXd ybuf, ypbuf, fbuf;

  ~IdaRun() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (yp) N_VDestroy(yp);
    if (mem) IDAFree(&mem);
    if (ctx) SUNContext_Free(&ctx);
  }
};

Eigen::Map<Eigen::VectorXd> view(N_Vector v) { return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))}; }

std::string flag_name(int flag) { return sundials_flag_name(IDAGetReturnFlagName, flag); }

void check(int flag, const char* call, IdaRun& r) {
  if (flag >= 0) return;
  std::ostringstream os;
  os << "IDA: " << call << " failed with " << flag_name(flag) << " (" << flag << ")";
  if (!r.message.empty()) os << ": " << r.message;
  throw SimulationError(os.str());
}

int residual_cb(sunrealtype t, N_Vector y, N_Vector yp, N_Vector res, void* data) {
  auto& r = *static_cast<IdaRun*>(data);
  try {
    r.ybuf = view(y);
    r.ypbuf = view(yp);
    r.dae->residual(t, r.ybuf, r.ypbuf, r.fbuf);
    view(res) = r.fbuf;
    return 0;
  } catch (...) {
    r.failure = failure_at(t, "IDA");
    return -1;
  }
}

int jac_cb(sunrealtype t, sunrealtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector,
           N_Vector) {
  auto& r = *static_cast<IdaRun*>(data);
  try {
    SUNMatZero(J);
    r.ybuf = view(y);
    r.ypbuf = view(yp);
    if (r.band)
      r.dae->jacobian(t, cj, r.ybuf, r.ypbuf, [&](int i, int j, double v) { SM_ELEMENT_B(J, i, j) += v; });
    else
      r.dae->jacobian(t, cj, r.ybuf, r.ypbuf, [&](int i, int j, double v) { SM_ELEMENT_D(J, i, j) += v; });
    return 0;
  } catch (...) {
    r.failure = failure_at(t, "IDA");
    return -1;
  }
}

int root_cb(sunrealtype t, N_Vector y, N_Vector, sunrealtype* g, void* data) {
  auto& r = *static_cast<IdaRun*>(data);
  r.ybuf = view(y);
  r.dae->events(t, r.ybuf, g);
  return 0;
}

/// An explicit ODE as F = y' - f(t, y).
class OdeAsDae : public Dae {
 public:
  explicit OdeAsDae(Ode& ode) : ode_(ode) {}
  int size() const override { return ode_.size(); }
  void residual(double t, const Eigen::VectorXd& y, const Eigen::VectorXd& yp, Eigen::VectorXd& r) override {
    ode_.rhs(t, y, f_);
    r = yp - f_;
  }
  bool jacobian(double t, double cj, const Eigen::VectorXd& y, const Eigen::VectorXd&,
                const std::function<void(int, int, double)>& put) override {
    ode_.band_jacobian(t, y, [&](int i, int j, double v) { put(i, j, -v); });
    for (int i = 0; i < size(); ++i) put(i, i, cj);
    return true;
  }
  int lower_bandwidth() const override { return ode_.lower_bandwidth(); }
  int upper_bandwidth() const override { return ode_.upper_bandwidth(); }
  int num_events() const override { return ode_.num_events(); }
  void events(double t, const Eigen::VectorXd& y, double* g) override { ode_.events(t, y, g); }
  Eigen::VectorXd initial_rates(double t0, const Eigen::VectorXd& y0) override {
    ode_.rhs(t0, y0, f_);
    return f_;
  }
  Eigen::VectorXd absolute_tolerances(const SimulationOptions& opt) const override {
    return detail::absolute_tolerances(ode_, opt);
  }

 private:
  Ode& ode_;
  Eigen::VectorXd f_;
};

}  // namespace

void integrate_ida(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
                   const OutputFn& out, std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  OdeAsDae dae(ode);
  SimulationOptions o = opt;
  if (opt.jacobian != SimulationOptions::Jacobian::Autodiff) o.jacobian = SimulationOptions::Jacobian::FiniteDifference;
  integrate_ida_dae(dae, y0, t_out, o, out, events, stats);
}

void integrate_ida_dae(Dae& dae, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
                       const OutputFn& out, std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  IdaRun r;
  r.dae = &dae;
  if (opt.linear_solver == SimulationOptions::LinearSolver::Sparse)
    throw ArgumentError("the sparse (KLU) solver is available with CVODE; use band or dense with IDA");
  r.band = opt.linear_solver != SimulationOptions::LinearSolver::Dense;
  const sunindextype N = dae.size();
  r.ctx = sundials_context();
  if (!r.ctx) throw SimulationError("IDA: SUNContext_Create failed");
  r.y = N_VNew_Serial(N, r.ctx);
  r.yp = N_VNew_Serial(N, r.ctx);
  if (!r.y || !r.yp) throw SimulationError("IDA: N_VNew_Serial failed");
  use_optimised_serial_ops(r.y);  // IDA's own vectors are cloned from these
  use_optimised_serial_ops(r.yp);
  view(r.y) = y0;
  view(r.yp) = dae.initial_rates(t_out[0], y0);
  r.mem = IDACreate(r.ctx);
  if (!r.mem) throw SimulationError("IDA: IDACreate failed");
  check(sundials_capture_errors(r.ctx, r.mem, IDASetErrHandlerFn, &r.message), "installing the error handler", r);
  check(IDAInit(r.mem, residual_cb, t_out[0], r.y, r.yp), "IDAInit", r);
  check(IDASetUserData(r.mem, &r), "IDASetUserData", r);
  N_Vector abstol = N_VNew_Serial(N, r.ctx);
  if (!abstol) throw SimulationError("IDA: N_VNew_Serial failed");
  view(abstol) = dae.absolute_tolerances(opt);
  const int tol_flag = IDASVtolerances(r.mem, opt.rtol, abstol);
  N_VDestroy(abstol);
  check(tol_flag, "IDASVtolerances", r);
  check(IDASetMaxNumSteps(r.mem, opt.max_steps), "IDASetMaxNumSteps", r);
  if (opt.max_step > 0) check(IDASetMaxStep(r.mem, opt.max_step), "IDASetMaxStep", r);
  if (t_out.size() > 1) {
    double h0 = dae.initial_step(t_out[0], y0, view(r.yp), opt);
    if (h0 > 0) {
      h0 = std::min(h0, 0.5 * std::abs(t_out[1] - t_out[0]));
      if (opt.max_step > 0) h0 = std::min(h0, opt.max_step);
      check(IDASetInitStep(r.mem, h0), "IDASetInitStep", r);
    }
  }
  const Eigen::VectorXd ids = dae.differential();
  if (ids.size() == N) {
    N_Vector id = N_VNew_Serial(N, r.ctx);
    if (!id) throw SimulationError("IDA: N_VNew_Serial failed");
    view(id) = ids;
    const int id_flag = IDASetId(r.mem, id);
    N_VDestroy(id);
    check(id_flag, "IDASetId", r);
    check(IDASetSuppressAlg(r.mem, SUNTRUE), "IDASetSuppressAlg", r);
  }
  const sunindextype ml = dae.lower_bandwidth(), mu = dae.upper_bandwidth();
  r.A = r.band ? SUNBandMatrix(N, mu, ml, r.ctx) : SUNDenseMatrix(N, N, r.ctx);
  if (!r.A) throw SimulationError("IDA: could not create the Jacobian matrix");
  r.LS = r.band ? SUNLinSol_Band(r.y, r.A, r.ctx) : SUNLinSol_Dense(r.y, r.A, r.ctx);
  if (!r.LS) throw SimulationError("IDA: could not create the linear solver");
  check(IDASetLinearSolver(r.mem, r.LS, r.A), "IDASetLinearSolver", r);
  if (opt.jacobian == SimulationOptions::Jacobian::Autodiff) check(IDASetJacFn(r.mem, jac_cb), "IDASetJacFn", r);
  const int nev = dae.num_events();
  if (nev > 0 && opt.backlash_events) check(IDARootInit(r.mem, nev, root_cb), "IDARootInit", r);
  out(0, t_out[0], y0);
  std::vector<int> found(static_cast<std::size_t>(std::max(nev, 1)));
  for (Eigen::Index k = 1; k < t_out.size(); ++k) {
    sunrealtype t = t_out[k - 1];
    while (true) {
      const int flag = IDASolve(r.mem, t_out[k], &t, r.y, r.yp, IDA_NORMAL);
      if (r.failure) std::rethrow_exception(r.failure);
      if (flag < 0) {
        std::ostringstream os;
        os << "IDA failed at " << state_summary(t, view(r.y)) << " with " << flag_name(flag) << " (" << flag << ")";
        if (!r.message.empty()) os << ": " << r.message;
        throw SimulationError(os.str());
      }
      if (flag == IDA_ROOT_RETURN) {
        check(IDAGetRootInfo(r.mem, found.data()), "IDAGetRootInfo", r);
        record_roots(found, nev, t, events);
        continue;
      }
      break;
    }
    check_reached("IDA", t, t_out[k], view(r.y));
    out(static_cast<int>(k), t, view(r.y));
  }
  long v = 0;
  IDAGetNumSteps(r.mem, &v); stats.steps = v;
  IDAGetNumResEvals(r.mem, &v); stats.rhs_evals = v;
  long lin_res = 0;
  IDAGetNumLinResEvals(r.mem, &lin_res); stats.rhs_evals += lin_res;
  IDAGetNumJacEvals(r.mem, &v); stats.jacobian_evals = v;
  IDAGetNumLinSolvSetups(r.mem, &v); stats.linear_setups = v;
  IDAGetNumErrTestFails(r.mem, &v); stats.error_test_failures = v;
  IDAGetNumNonlinSolvIters(r.mem, &v); stats.nonlinear_iterations = v;
  IDAGetNumNonlinSolvConvFails(r.mem, &v); stats.nonlinear_convergence_failures = v;
}

}  // namespace detail
}  // namespace flexdyn
