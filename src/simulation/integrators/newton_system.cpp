// The Newton systems and callbacks SUNDIALS' implicit integrators share (newton_system.hpp).
#include "newton_system.hpp"

#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <sstream>

#include "block_band_lu.hpp"
#include "schur_band_solver.hpp"
#include "serial_vector_ops.hpp"
#include "sundials_support.hpp"

namespace flexdyn {
namespace detail {

Eigen::Map<Eigen::VectorXd> view(N_Vector v) { return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))}; }

// --- the block-banded reduced Newton system ------------------------------------------------------
// The integrators' Newton matrix is I - gamma J with J = [[0, I], [A_x, A_v]] in (positions, rates). With
// the positions' rows eliminated (dx = b_x + gamma dv) the rates solve
//   S dv = b_v + gamma A_x b_x,   S = I - gamma A_v - gamma^2 A_x,
// and when the ODE declares a block band (newton_block_size), A_x, A_v and S are kept as
// block-banded matrices: the integrator gets our linear-system function (so it keeps no band copy of its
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
      throw SimulationError("the ODE's Newton blocks (" + std::to_string(b) + ") do not divide its " +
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

namespace {

BlockNewton& block_newton(SUNLinearSolver LS) { return *static_cast<BlockNewton*>(LS->content); }

/// The linear solver over BlockNewton (owned by the run, not by the solver); the matrix the
/// integrator is given is a placeholder that only names the type.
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

SundialsRun& run_of(void* data) { return *static_cast<SundialsRun*>(data); }

}  // namespace

SundialsRun::SundialsRun(Ode& o, const char* name) : ode(&o), integrator(name) {}

SundialsRun::~SundialsRun() {
  if (LS) SUNLinSolFree(LS);
  if (A) SUNMatDestroy(A);
  if (y) N_VDestroy(y);
  if (ctx) SUNContext_Free(&ctx);
}

void SundialsRun::check(int flag, const char* call, const std::string& flag_name) const {
  if (flag >= 0) return;
  std::ostringstream os;
  os << integrator << ": " << call << " failed with " << flag_name << " (" << flag << ")";
  if (!message.empty()) os << ": " << message;
  throw SimulationError(os.str());
}

void SundialsRun::create_state(const Eigen::VectorXd& y0) {
  ctx = sundials_context();
  if (!ctx) throw SimulationError(std::string(integrator) + ": SUNContext_Create failed");
  y = N_VNew_Serial(static_cast<sunindextype>(y0.size()), ctx);
  if (!y) throw SimulationError(std::string(integrator) + ": N_VNew_Serial failed");
  // optimised vector kernels, fused ones included (the integrators' own vectors are cloned from
  // y and inherit them)
  use_optimised_serial_ops(y);
  view(y) = y0;
}

void SundialsRun::create_newton_solver(const SimulationOptions& opt) {
  const sunindextype N = ode->size(), ml = ode->lower_bandwidth(), mu = ode->upper_bandwidth();
  SimulationOptions::LinearSolver solver = opt.linear_solver;
  if (solver == SimulationOptions::LinearSolver::ReducedBand && ode->positions.empty())  // nothing to reduce:
    solver = ml >= N - 1 && mu >= N - 1 ? SimulationOptions::LinearSolver::Dense  // a full band is dense
                                        : SimulationOptions::LinearSolver::Band;
  band = solver != SimulationOptions::LinearSolver::Dense && solver != SimulationOptions::LinearSolver::Sparse;
  sparse = solver == SimulationOptions::LinearSolver::Sparse;
  if (sparse && opt.jacobian != SimulationOptions::Jacobian::Autodiff)
    throw ArgumentError(std::string("the sparse (KLU) solver needs the autodiff Jacobian (") + integrator +
                        " has no sparse difference quotients)");
  const bool blocks = solver == SimulationOptions::LinearSolver::ReducedBand && ode->newton_block_size > 0 &&
                      opt.jacobian == SimulationOptions::Jacobian::Autodiff;
  if (blocks) {
    block = std::make_unique<BlockNewton>(*ode);
    A = make_placeholder_matrix(ctx);
  } else if (sparse)
    A = SUNSparseMatrix(N, N, static_cast<sunindextype>(ode->jacobian_nonzeros()) + N, CSC_MAT, ctx);
  else if (solver == SimulationOptions::LinearSolver::ReducedBand)
    A = SUNBandMatrixStorage(N, mu, ml, mu, ctx);  // never factored: no room for pivoting
  else
    A = band ? SUNBandMatrix(N, mu, ml, ctx) : SUNDenseMatrix(N, N, ctx);
  if (!A) throw SimulationError(std::string(integrator) + ": could not create the Jacobian matrix");
  switch (solver) {
    case SimulationOptions::LinearSolver::Dense: LS = SUNLinSol_Dense(y, A, ctx); break;
    case SimulationOptions::LinearSolver::Band: LS = SUNLinSol_Band(y, A, ctx); break;
    case SimulationOptions::LinearSolver::ReducedBand:
      LS = blocks ? make_block_solver(*block, ctx) : make_schur_solver(*ode, ctx);
      break;
    case SimulationOptions::LinearSolver::Sparse: LS = SUNLinSol_KLU(y, A, ctx); break;
  }
  if (!LS) throw SimulationError(std::string(integrator) + ": could not create the linear solver");
}

int SundialsRun::rhs(double t, N_Vector yv, N_Vector ydot) {
  try {
    ybuf = view(yv);
    ode->rhs(t, ybuf, fbuf);
    view(ydot) = fbuf;
    return 0;
  } catch (...) {
    failure = failure_at(t, integrator);
    return -1;
  }
}

/// The Jacobian's entries into the compressed-sparse-column matrix J (diagonal always present, so
/// that the integrator's I - gamma J keeps the pattern); KLU re-analyses when the pattern changes.
void SundialsRun::fill_sparse(SUNMatrix J) {
  const sunindextype N = SM_COLUMNS_S(J);
  for (sunindextype i = 0; i < N; ++i) triplets.emplace_back(static_cast<int>(i), static_cast<int>(i), 0.0);
  std::sort(triplets.begin(), triplets.end(), [](const auto& a, const auto& b) {
    return std::get<1>(a) != std::get<1>(b) ? std::get<1>(a) < std::get<1>(b) : std::get<0>(a) < std::get<0>(b);
  });
  std::vector<sunindextype> ptr(static_cast<std::size_t>(N + 1), 0), idx;
  std::vector<sunrealtype> val;
  int last_col = -1;
  for (const auto& [row, col, v] : triplets) {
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
    throw SimulationError(std::string(integrator) + ": could not grow the sparse Jacobian to " + std::to_string(nnz) +
                          " entries");
  std::copy(ptr.begin(), ptr.end(), SM_INDEXPTRS_S(J));
  std::copy(idx.begin(), idx.end(), SM_INDEXVALS_S(J));
  std::copy(val.begin(), val.end(), SM_DATA_S(J));
  if (!pattern_ptr.empty() && (ptr != pattern_ptr || idx != pattern_idx))
    SUNLinSol_KLUReInit(LS, J, nnz, SUNKLU_REINIT_PARTIAL);
  pattern_ptr = std::move(ptr);
  pattern_idx = std::move(idx);
  triplets.clear();
}

int SundialsRun::jacobian(double t, N_Vector yv, SUNMatrix J) {
  try {
    ybuf = view(yv);
    if (sparse) {
      ode->band_jacobian(t, ybuf, [&](int i, int j, double v) { triplets.emplace_back(i, j, v); });
      fill_sparse(J);
      return 0;
    }
    SUNMatZero(J);
    if (band)
      ode->band_jacobian(t, ybuf, [&](int i, int j, double v) { SM_ELEMENT_B(J, i, j) = v; });
    else
      ode->band_jacobian(t, ybuf, [&](int i, int j, double v) { SM_ELEMENT_D(J, i, j) = v; });
    return 0;
  } catch (...) {
    failure = failure_at(t, integrator);
    return -1;
  }
}

int SundialsRun::project(double t, N_Vector yv, N_Vector corr) {
  try {
    ybuf = view(yv);
    fbuf = ybuf;
    ode->project(t, fbuf);
    view(corr) = fbuf - ybuf;
    return 0;
  } catch (...) {
    failure = failure_at(t, integrator);
    return -1;
  }
}

int SundialsRun::roots(double t, N_Vector yv, double* g) {
  ybuf = view(yv);
  ode->events(t, ybuf, g);
  return 0;
}

int SundialsRun::block_linsys(double t, N_Vector yv, int jok, int* jcur, double gamma) {
  BlockNewton& bn = *block;
  try {
    *jcur = jok ? SUNFALSE : SUNTRUE;
    if (!jok) {
      ybuf = view(yv);
      bn.Ax.set_zero();
      bn.Av.set_zero();
      ode->band_jacobian(t, ybuf, [&bn](int i, int j, double v) { bn.put(i, j, v); });
    }
    bn.form(gamma);
    return 0;
  } catch (...) {
    failure = failure_at(t, integrator);
    return -1;
  }
}

int sundials_rhs(double t, N_Vector y, N_Vector ydot, void* run) { return run_of(run).rhs(t, y, ydot); }
int sundials_jacobian(double t, N_Vector y, N_Vector, SUNMatrix J, void* run, N_Vector, N_Vector, N_Vector) {
  return run_of(run).jacobian(t, y, J);
}
int sundials_roots(double t, N_Vector y, double* g, void* run) { return run_of(run).roots(t, y, g); }
int sundials_project(double t, N_Vector y, N_Vector corr, double, N_Vector, void* run) {
  return run_of(run).project(t, y, corr);
}

int SundialsRun::set_tolerances(const Eigen::VectorXd& t_out, const Eigen::VectorXd& y0,
                                const SimulationOptions& opt, const std::function<int(N_Vector)>& set) {
  const Eigen::VectorXd atol = absolute_tolerances(*ode, opt);
  check_rate_scale(integrator, *ode, t_out, y0, atol, opt.rtol);
  N_Vector abstol = N_VNew_Serial(static_cast<sunindextype>(atol.size()), ctx);
  if (!abstol) throw SimulationError(std::string(integrator) + ": N_VNew_Serial failed");
  view(abstol) = atol;
  const int flag = set(abstol);
  N_VDestroy(abstol);
  return flag;
}

void step_to_outputs(SundialsRun& r, const StepperCalls& s, const Eigen::VectorXd& t_out, long max_steps,
                     bool project_outputs, int nev, const OutputFn& out, std::vector<std::pair<double, int>>& events) {
  const Eigen::Index K = t_out.size();
  std::vector<int> found(static_cast<std::size_t>(std::max(nev, 1)));
  N_Vector y_dense = N_VClone(r.y);
  if (!y_dense) throw SimulationError(s.describe + ": N_VClone failed");
  use_optimised_serial_ops(y_dense);
  const std::unique_ptr<_generic_N_Vector, void (*)(N_Vector)> guard(y_dense, N_VDestroy);
  Eigen::VectorXd y_out(view(r.y).size());
  double t = t_out[0];
  auto fail = [&](int flag) {
    std::ostringstream os;
    os << s.describe << " failed at " << state_summary(t, view(r.y)) << " with " << s.flag_name(flag) << " (" << flag
       << ")";
    if (!r.message.empty()) os << ": " << r.message;
    throw SimulationError(os.str());
  };
  auto call = [&](int flag, const char* what) { r.check(flag, what, s.flag_name(flag)); };
  long steps = 0;
  for (Eigen::Index k = 1; k < K;) {
    const int flag = s.one_step(t_out[K - 1], &t);
    if (r.failure) std::rethrow_exception(r.failure);
    if (flag < 0) fail(flag);
    if (flag != s.root_return && ++steps > max_steps) {
      r.message = "more than max_steps = " + std::to_string(max_steps) + " steps before the output at t = " +
                  std::to_string(t_out[k]);
      fail(s.too_much_work);
    }
    if (flag == s.root_return) {
      call(s.root_info(found.data()), "GetRootInfo");
      record_roots(found, nev, t, events);
      if (r.ode->stops_at_events()) {  // the outputs before the root, then back to the hybrid driver
        for (; k < K && t_out[k] < t; ++k) {
          call(s.dky(t_out[k], y_dense), "GetDky");
          y_out = view(y_dense);
          check_reached(s.describe.c_str(), t_out[k], t_out[k], y_out);
          if (project_outputs) r.ode->project(t_out[k], y_out);
          out(static_cast<int>(k), t_out[k], y_out);
        }
        check_reached(s.describe.c_str(), t, t, view(r.y));
        r.ode->stop.reached = true;
        r.ode->stop.t = t;
        r.ode->stop.y = view(r.y);
        if (project_outputs) r.ode->project(t, r.ode->stop.y);
        return;
      }
    }
    // the step reached t_n (beyond t after a root): every output up to it lies in the last step
    double t_n = t;
    call(s.current_time(&t_n), "GetCurrentTime");
    const bool at_stop = flag == s.tstop_return;
    for (; k < K && (t_out[k] <= t_n || (at_stop && k + 1 == K)); ++k) {
      if (at_stop && k + 1 == K) {
        check_reached(s.describe.c_str(), t, t_out[k], view(r.y));
        y_out = view(r.y);
      } else {
        call(s.dky(t_out[k], y_dense), "GetDky");
        y_out = view(y_dense);
        check_reached(s.describe.c_str(), t_out[k], t_out[k], y_out);
      }
      if (project_outputs) r.ode->project(t_out[k], y_out);
      out(static_cast<int>(k), t_out[k], y_out);
      steps = 0;
    }
  }
}

}  // namespace detail
}  // namespace flexdyn
