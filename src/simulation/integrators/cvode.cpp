// CVODE (SUNDIALS 6.4; the calls that changed in 7.x are isolated below): BDF,
// Newton iteration, band or dense direct linear solver, the Jacobian from the
// ODE's autodiff band or CVODE's difference quotients, root finding for events.
// The SUNDIALS objects are owned by an RAII holder; every return code is checked.
#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <memory>
#include <tuple>
#include <cstdlib>
#include <exception>
#include <sstream>

#include "block_band_lu.hpp"
#include "ode.hpp"
#include "schur_band_solver.hpp"
#include "sundials_support.hpp"

#include <Eigen/LU>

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
  bool sparse = false;
  std::vector<std::tuple<int, int, double>> triplets;  ///< sparse Jacobian entries (row, col, value)
  std::vector<sunindextype> pattern_ptr, pattern_idx;  ///< the CSC pattern KLU last analysed
  std::string message;          ///< the last message of SUNDIALS' error handler
  std::exception_ptr failure;   ///< an exception thrown inside a callback
  Eigen::VectorXd ybuf, fbuf;
  std::unique_ptr<struct BlockNewton> block;  ///< the block-banded reduced Newton system, if used

  ~CvodeRun();
};

// --- the block-banded reduced Newton system ------------------------------------------------------
// CVODE's Newton matrix is I - gamma J with J = [[0, I], [A_x, A_v]] in (positions, rates). With
// the positions' rows eliminated (dx = b_x + gamma dv) the rates solve
//   S dv = b_v + gamma A_x b_x,   S = I - gamma A_v - gamma^2 A_x,
// and when the ODE declares a block band (newton_block_size), A_x, A_v and S are kept as
// block-banded matrices: CVODE gets our linear-system function (so it keeps no band copy of its
// own), a placeholder matrix and a linear solver that factors S by block LU.
struct BlockNewton {
  BlockBandMatrix Ax, Av, S;
  std::vector<int> pos, vel;            ///< full index of reduced position / rate k
  std::vector<int> pos_of, vel_of;      ///< reduced index of a full index (-1: not one)
  double gamma = 0;                     ///< the gamma S was formed with
  std::vector<double> bx, dv;           ///< b's positions; the rates' right-hand side, then dv
  sunindextype last_flag = 0;

  explicit BlockNewton(const Ode& ode)
      : pos(ode.positions), vel(ode.rates), pos_of(static_cast<std::size_t>(ode.size()), -1),
        vel_of(static_cast<std::size_t>(ode.size()), -1), bx(ode.positions.size()),
        dv(ode.positions.size()) {
    const int m = static_cast<int>(pos.size()), b = ode.newton_block_size;
    if (b <= 0 || m % b != 0)
      throw SimulationError("CVODE: the ODE's Newton blocks (" + std::to_string(b) + ") do not divide its " +
                            std::to_string(m) + " rates");
    for (int k = 0; k < m; ++k) {
      pos_of[static_cast<std::size_t>(pos[static_cast<std::size_t>(k)])] = k;
      vel_of[static_cast<std::size_t>(vel[static_cast<std::size_t>(k)])] = k;
    }
    Ax = BlockBandMatrix(m / b, b, ode.newton_block_lower, ode.newton_block_upper);
    Av = Ax;
    S = Ax;
  }

  /// An entry of J: rates' rows go to A_x or A_v (the positions' rows are [0, I] by construction).
  void put(int row, int col, double v) {
    const int i = vel_of[static_cast<std::size_t>(row)];
    if (i < 0) return;
    const int jx = pos_of[static_cast<std::size_t>(col)], jv = vel_of[static_cast<std::size_t>(col)];
    const int b = Ax.block_size(), j = jx >= 0 ? jx : jv;
    if (j < 0 || !Ax.in_band(i / b, j / b)) return;  // outside the declared blocks: neglected
    (jx >= 0 ? Ax : Av).at(i, j) = v;
  }

  /// S = I - g A_v - g^2 A_x, factored by the solver's setup.
  void form(double g) {
    gamma = g;
    const std::vector<double>&ax = Ax.data(), &av = Av.data();
    std::vector<double>& s = S.data();
    for (std::size_t k = 0; k < s.size(); ++k) s[k] = -g * av[k] - g * g * ax[k];
    const int b = S.block_size();
    for (int I = 0; I < S.blocks(); ++I)
      for (int c = 0; c < b; ++c) S.block(I, I)[c * b + c] += 1.0;
  }

  /// xx = (I - gamma J)^-1 bb with the factors of S.
  void solve(const double* bb, double* xx) {
    const std::size_t m = pos.size();
    for (std::size_t k = 0; k < m; ++k) bx[k] = bb[pos[k]];
    Ax.multiply(bx.data(), dv.data());
    for (std::size_t k = 0; k < m; ++k) dv[k] = bb[vel[k]] + gamma * dv[k];
    block_band_solve(S, dv.data());
    for (std::size_t k = 0; k < m; ++k) {
      xx[vel[k]] = dv[k];
      xx[pos[k]] = bx[k] + gamma * dv[k];
    }
  }
};

CvodeRun::~CvodeRun() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (mem) CVodeFree(&mem);
    if (ctx) SUNContext_Free(&ctx);
}


std::string flag_name(int flag) { return sundials_flag_name(CVodeGetReturnFlagName, flag); }

void check(int flag, const char* call, CvodeRun& r) {
  if (flag >= 0) return;
  std::ostringstream os;
  os << "CVODE: " << call << " failed with " << flag_name(flag) << " (" << flag << ")";
  if (!r.message.empty()) os << ": " << r.message;
  throw SimulationError(os.str());
}

Eigen::Map<Eigen::VectorXd> view(N_Vector v) { return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))}; }

int rhs_cb(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto& r = *static_cast<CvodeRun*>(data);
  try {
    r.ybuf = view(y);
    r.ode->rhs(t, r.ybuf, r.fbuf);
    view(ydot) = r.fbuf;
    return 0;
  } catch (...) {
    r.failure = failure_at(t, "CVODE");
    return -1;
  }
}

/// The Jacobian's entries into the compressed-sparse-column matrix J (diagonal always present, so
/// that CVODE's I - gamma J keeps the pattern); KLU re-analyses when the pattern changes.
void fill_sparse(CvodeRun& r, SUNMatrix J) {
  const sunindextype N = SM_COLUMNS_S(J);
  for (sunindextype i = 0; i < N; ++i) r.triplets.emplace_back(static_cast<int>(i), static_cast<int>(i), 0.0);
  std::sort(r.triplets.begin(), r.triplets.end(), [](const auto& a, const auto& b) {
    return std::get<1>(a) != std::get<1>(b) ? std::get<1>(a) < std::get<1>(b) : std::get<0>(a) < std::get<0>(b);
  });
  std::vector<sunindextype> ptr(static_cast<std::size_t>(N + 1), 0), idx;
  std::vector<sunrealtype> val;
  int last_col = -1;
  for (const auto& [row, col, v] : r.triplets) {
    if (col == last_col && idx.back() == row) {  // a repeated entry (the diagonal)
      val.back() += v;
      continue;
    }
    idx.push_back(row);
    val.push_back(v);
    ++ptr[static_cast<std::size_t>(col + 1)];
    last_col = col;
  }
  for (sunindextype c = 0; c < N; ++c) ptr[static_cast<std::size_t>(c + 1)] += ptr[static_cast<std::size_t>(c)];
  const auto nnz = static_cast<sunindextype>(idx.size());
  if (SM_NNZ_S(J) < nnz && SUNSparseMatrix_Reallocate(J, nnz) != 0)
    throw SimulationError("CVODE: could not grow the sparse Jacobian to " + std::to_string(nnz) + " entries");
  std::copy(ptr.begin(), ptr.end(), SM_INDEXPTRS_S(J));
  std::copy(idx.begin(), idx.end(), SM_INDEXVALS_S(J));
  std::copy(val.begin(), val.end(), SM_DATA_S(J));
  if (!r.pattern_ptr.empty() && (ptr != r.pattern_ptr || idx != r.pattern_idx))
    SUNLinSol_KLUReInit(r.LS, J, nnz, SUNKLU_REINIT_PARTIAL);
  r.pattern_ptr = std::move(ptr);
  r.pattern_idx = std::move(idx);
  r.triplets.clear();
}

int jac_cb(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
  auto& r = *static_cast<CvodeRun*>(data);
  try {
    r.ybuf = view(y);
    if (r.sparse) {
      r.ode->band_jacobian(t, r.ybuf, [&](int i, int j, double v) { r.triplets.emplace_back(i, j, v); });
      fill_sparse(r, J);
      return 0;
    }
    SUNMatZero(J);
    if (r.band)
      r.ode->band_jacobian(t, r.ybuf, [&](int i, int j, double v) { SM_ELEMENT_B(J, i, j) = v; });
    else
      r.ode->band_jacobian(t, r.ybuf, [&](int i, int j, double v) { SM_ELEMENT_D(J, i, j) = v; });
    return 0;
  } catch (...) {
    r.failure = failure_at(t, "CVODE");
    return -1;
  }
}

// corr = P(y) - y, the move back onto the system's invariants
int proj_cb(sunrealtype t, N_Vector y, N_Vector corr, sunrealtype, N_Vector, void* data) {
  auto& r = *static_cast<CvodeRun*>(data);
  try {
    r.ybuf = view(y);
    r.fbuf = r.ybuf;
    r.ode->project(t, r.fbuf);
    view(corr) = r.fbuf - r.ybuf;
    return 0;
  } catch (...) {
    r.failure = failure_at(t, "CVODE");
    return -1;
  }
}

int root_cb(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
  auto& r = *static_cast<CvodeRun*>(data);
  r.ybuf = view(y);
  r.ode->events(t, r.ybuf, g);
  return 0;
}


// CVODE's linear-system function: J (when CVODE does not let us reuse it) and S = I - gamma J reduced.
int block_linsys_cb(sunrealtype t, N_Vector y, N_Vector, SUNMatrix, sunbooleantype jok, sunbooleantype* jcur, sunrealtype gamma,
                    void* data, N_Vector, N_Vector, N_Vector) {
  auto& r = *static_cast<CvodeRun*>(data);
  BlockNewton& bn = *r.block;
  try {
    *jcur = jok ? SUNFALSE : SUNTRUE;
    if (!jok) {
      r.ybuf = view(y);
      bn.Ax.set_zero();
      bn.Av.set_zero();
      r.ode->band_jacobian(t, r.ybuf, [&bn](int i, int j, double v) { bn.put(i, j, v); });
    }
    bn.form(gamma);
    return 0;
  } catch (...) {
    r.failure = failure_at(t, "CVODE");
    return -1;
  }
}

BlockNewton& block_newton(SUNLinearSolver LS) { return *static_cast<BlockNewton*>(LS->content); }

/// The linear solver over BlockNewton (owned by the run, not by the solver); the matrix CVODE is
/// given is a placeholder that only names the type.
SUNLinearSolver make_block_solver(BlockNewton& bn, SUNContext ctx) {
  SUNLinearSolver LS = SUNLinSolNewEmpty(ctx);
  if (!LS) return nullptr;
  LS->content = &bn;
  LS->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  LS->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
  LS->ops->setup = [](SUNLinearSolver L, SUNMatrix) {
    BlockNewton& b = block_newton(L);
    b.last_flag = block_band_factor(b.S) ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;  // > 0: recoverable
    return static_cast<int>(b.last_flag);
  };
  LS->ops->solve = [](SUNLinearSolver L, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
    block_newton(L).solve(N_VGetArrayPointer(b), N_VGetArrayPointer(x));
    return view(x).allFinite() ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;  // > 0: recoverable
  };
  LS->ops->lastflag = [](SUNLinearSolver L) { return block_newton(L).last_flag; };
  LS->ops->free = [](SUNLinearSolver L) {
    if (!L) return 0;
    L->content = nullptr;
    SUNLinSolFreeEmpty(L);
    return 0;
  };
  return LS;
}

SUNMatrix make_placeholder_matrix(SUNContext ctx) {
  SUNMatrix A = SUNMatNewEmpty(ctx);
  if (A) A->ops->getid = [](SUNMatrix) { return SUNMATRIX_CUSTOM; };
  return A;
}

}  // namespace

void integrate_cvode(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
                     const OutputFn& out, std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  CvodeRun r;
  r.ode = &ode;
  const sunindextype N = ode.size();
  r.ctx = sundials_context();
  if (!r.ctx) throw SimulationError("CVODE: SUNContext_Create failed");
  r.y = N_VNew_Serial(N, r.ctx);
  if (!r.y) throw SimulationError("CVODE: N_VNew_Serial failed");
  view(r.y) = y0;
  r.mem = CVodeCreate(CV_BDF, r.ctx);
  if (!r.mem) throw SimulationError("CVODE: CVodeCreate failed");
  check(sundials_capture_errors(r.ctx, r.mem, CVodeSetErrHandlerFn, &r.message), "installing the error handler", r);
  check(CVodeInit(r.mem, rhs_cb, t_out[0], r.y), "CVodeInit", r);
  check(CVodeSetUserData(r.mem, &r), "CVodeSetUserData", r);
  N_Vector abstol = N_VNew_Serial(N, r.ctx);
  if (!abstol) throw SimulationError("CVODE: N_VNew_Serial failed");
  const Eigen::VectorXd atol = absolute_tolerances(ode, opt);
  check_rate_scale("CVODE", ode, t_out, y0, atol, opt.rtol);
  view(abstol) = atol;
  const int tol_flag = CVodeSVtolerances(r.mem, opt.rtol, abstol);  // CVODE keeps its own copy
  N_VDestroy(abstol);
  check(tol_flag, "CVodeSVtolerances", r);
  check(CVodeSetMaxNumSteps(r.mem, opt.max_steps), "CVodeSetMaxNumSteps", r);
  if (opt.max_step > 0) check(CVodeSetMaxStep(r.mem, opt.max_step), "CVodeSetMaxStep", r);
  const sunindextype ml = ode.lower_bandwidth(), mu = ode.upper_bandwidth();
  SimulationOptions::LinearSolver solver = opt.linear_solver;
  if (solver == SimulationOptions::LinearSolver::ReducedBand && ode.positions.empty())  // nothing to reduce:
    solver = ml >= N - 1 && mu >= N - 1 ? SimulationOptions::LinearSolver::Dense  // a full band is dense
                                        : SimulationOptions::LinearSolver::Band;
  r.band = solver != SimulationOptions::LinearSolver::Dense && solver != SimulationOptions::LinearSolver::Sparse;
  r.sparse = solver == SimulationOptions::LinearSolver::Sparse;
  if (r.sparse && opt.jacobian != SimulationOptions::Jacobian::Autodiff)
    throw ArgumentError("the sparse (KLU) solver needs the autodiff Jacobian (CVODE has no sparse difference quotients)");
  const bool blocks = solver == SimulationOptions::LinearSolver::ReducedBand && ode.newton_block_size > 0 &&
                      opt.jacobian == SimulationOptions::Jacobian::Autodiff;
  if (blocks) {
    r.block = std::make_unique<BlockNewton>(ode);
    r.A = make_placeholder_matrix(r.ctx);
  } else if (r.sparse)
    r.A = SUNSparseMatrix(N, N, static_cast<sunindextype>(ode.jacobian_nonzeros()) + N, CSC_MAT, r.ctx);
  else if (solver == SimulationOptions::LinearSolver::ReducedBand)
    r.A = SUNBandMatrixStorage(N, mu, ml, mu, r.ctx);  // never factored: no room for pivoting
  else
    r.A = r.band ? SUNBandMatrix(N, mu, ml, r.ctx) : SUNDenseMatrix(N, N, r.ctx);
  if (!r.A) throw SimulationError("CVODE: could not create the Jacobian matrix");
  switch (solver) {
    case SimulationOptions::LinearSolver::Dense: r.LS = SUNLinSol_Dense(r.y, r.A, r.ctx); break;
    case SimulationOptions::LinearSolver::Band: r.LS = SUNLinSol_Band(r.y, r.A, r.ctx); break;
    case SimulationOptions::LinearSolver::ReducedBand:
      r.LS = blocks ? make_block_solver(*r.block, r.ctx) : make_schur_solver(ode, r.ctx);
      break;
    case SimulationOptions::LinearSolver::Sparse: r.LS = SUNLinSol_KLU(r.y, r.A, r.ctx); break;
  }
  if (!r.LS) throw SimulationError("CVODE: could not create the linear solver");
  check(CVodeSetLinearSolver(r.mem, r.LS, r.A), "CVodeSetLinearSolver", r);
  if (blocks) check(CVodeSetLinSysFn(r.mem, block_linsys_cb), "CVodeSetLinSysFn", r);
  else if (opt.jacobian == SimulationOptions::Jacobian::Autodiff) check(CVodeSetJacFn(r.mem, jac_cb), "CVodeSetJacFn", r);
  if (ode.has_projection()) {
    check(CVodeSetProjFn(r.mem, proj_cb), "CVodeSetProjFn", r);
    check(CVodeSetProjErrEst(r.mem, SUNFALSE), "CVodeSetProjErrEst", r);
  }
  const int nev = ode.num_events();
  if (nev > 0 && opt.backlash_events) check(CVodeRootInit(r.mem, nev, root_cb), "CVodeRootInit", r);
  out(0, t_out[0], y0);
  std::vector<int> found(static_cast<std::size_t>(std::max(nev, 1)));
  for (Eigen::Index k = 1; k < t_out.size(); ++k) {
    sunrealtype t = t_out[k - 1];
    while (true) {
      const int flag = CVode(r.mem, t_out[k], r.y, &t, CV_NORMAL);
      if (r.failure) std::rethrow_exception(r.failure);
      if (flag < 0) {
        std::ostringstream os;
        os << "CVODE failed at " << state_summary(t, view(r.y)) << " with " << flag_name(flag) << " ("
           << flag << ")";
        if (!r.message.empty()) os << ": " << r.message;
        throw SimulationError(os.str());
      }
      if (flag == CV_ROOT_RETURN) {
        check(CVodeGetRootInfo(r.mem, found.data()), "CVodeGetRootInfo", r);
        record_roots(found, nev, t, events);
        continue;
      }
      break;
    }
    check_reached("CVODE", t, t_out[k], view(r.y));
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
