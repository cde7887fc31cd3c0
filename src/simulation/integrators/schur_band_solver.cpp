// The reduced (Schur) band linear solver of CVODE's Newton systems (schur_band_solver.hpp).
#include "schur_band_solver.hpp"

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/LU>
#include <algorithm>
#include <vector>

namespace flexdyn {
namespace detail {
namespace {

// --- the second-order (Schur) reduction of the Newton system ------------------------------------
// CVODE's Newton matrix is A = I - gamma J with J = [[0, I], [A_x, A_v]] in (positions, rates):
// its position rows are exactly [I, -gamma I]. Eliminating the position corrections leaves the
// rates' system S dv = b_v - A_vx b_x with S = A_vv - A_vx A_xv (half the size and half the
// bandwidth, so about 8x cheaper to factor), then dx = b_x - A_xv dv. S is factored by SUNDIALS'
// own band solver.
struct SchurContent {
  std::vector<sunindextype> pos, vel;  // paired: vel[k] is the rate of pos[k]
  sunindextype m = 0, rml = 0, rmu = 0;
  SUNMatrix S = nullptr;
  SUNLinearSolver inner = nullptr;
  N_Vector rv = nullptr;
  sunindextype last_flag = 0;
  // small systems: a dense LU (Eigen's blocked kernels beat a band loop below ~100 unknowns)
  bool dense = false;
  Eigen::MatrixXd Sd;
  // A_vx within the reduced band (row i: columns i - rml .. i + rmu) and the diagonal of A_xv,
  // copied out of A at every setup so that the solves read contiguous memory
  Eigen::MatrixXd Avx;
  Eigen::VectorXd Axv;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
};

/// A(i, j) of a band or dense matrix (zero outside the band).
struct Entries {
  explicit Entries(SUNMatrix A) : A(A), dense(SUNMatGetID(A) == SUNMATRIX_DENSE) {
    if (!dense) {
      mu = SM_UBAND_B(A);
      ml = SM_LBAND_B(A);
    }
  }
  double operator()(sunindextype i, sunindextype j) const {
    if (dense) return SM_ELEMENT_D(A, i, j);
    if (j - i > mu || i - j > ml) return 0.0;
    return SM_ELEMENT_B(A, i, j);
  }
  SUNMatrix A;
  bool dense;
  sunindextype mu = 0, ml = 0;
};

SchurContent& schur(SUNLinearSolver LS) { return *static_cast<SchurContent*>(LS->content); }

int schur_setup(SUNLinearSolver LS, SUNMatrix A) {
  SchurContent& c = schur(LS);
  const Entries entry(A);
  const sunindextype width = c.rml + c.rmu + 1;
  for (sunindextype i = 0; i < c.m; ++i) {
    c.Axv[i] = entry(c.pos[i], c.vel[i]);
    for (sunindextype k = 0; k < width; ++k) {
      const sunindextype j = i - c.rml + k;
      c.Avx(k, i) = (j >= 0 && j < c.m) ? entry(c.vel[i], c.pos[j]) : 0.0;
    }
  }
  if (c.dense) {
    c.Sd.setZero();
    for (sunindextype i = 0; i < c.m; ++i)
      for (sunindextype j = std::max<sunindextype>(0, i - c.rml); j <= std::min(c.m - 1, i + c.rmu); ++j)
        c.Sd(i, j) = entry(c.vel[i], c.vel[j]) - entry(c.vel[i], c.pos[j]) * entry(c.pos[j], c.vel[j]);
    c.lu.compute(c.Sd);
    c.last_flag = 0;
    return 0;
  }
  SUNMatZero(c.S);
  for (sunindextype i = 0; i < c.m; ++i)
    for (sunindextype j = std::max<sunindextype>(0, i - c.rml); j <= std::min(c.m - 1, i + c.rmu); ++j)
      SM_ELEMENT_B(c.S, i, j) = entry(c.vel[i], c.vel[j]) - entry(c.vel[i], c.pos[j]) * entry(c.pos[j], c.vel[j]);
  const int flag = SUNLinSolSetup(c.inner, c.S);
  c.last_flag = SUNLinSolLastFlag(c.inner);
  return flag;
}

int schur_solve(SUNLinearSolver LS, SUNMatrix, N_Vector x, N_Vector b, sunrealtype tol) {
  SchurContent& c = schur(LS);
  const sunrealtype* bb = N_VGetArrayPointer(b);
  sunrealtype* xx = N_VGetArrayPointer(x);
  sunrealtype* r = N_VGetArrayPointer(c.rv);
  for (sunindextype i = 0; i < c.m; ++i) {
    sunrealtype v = bb[c.vel[i]];
    const double* a = c.Avx.col(i).data();
    const sunindextype j0 = std::max<sunindextype>(0, i - c.rml), j1 = std::min(c.m - 1, i + c.rmu);
    for (sunindextype j = j0; j <= j1; ++j) v -= a[j - i + c.rml] * bb[c.pos[j]];
    r[i] = v;
  }
  if (c.dense) {
    Eigen::Map<Eigen::VectorXd> rm(r, c.m);
    rm = c.lu.solve(Eigen::VectorXd(rm));
    if (!rm.allFinite()) return SUNLS_PACKAGE_FAIL_REC;
  } else {
    const int flag = SUNLinSolSolve(c.inner, c.S, c.rv, c.rv, tol);
    if (flag != 0) return flag;
  }
  for (sunindextype i = 0; i < c.m; ++i) {
    xx[c.vel[i]] = r[i];
    xx[c.pos[i]] = bb[c.pos[i]] - c.Axv[i] * r[i];
  }
  return 0;
}

int schur_free(SUNLinearSolver LS) {
  if (!LS) return 0;
  auto* c = static_cast<SchurContent*>(LS->content);
  if (c) {
    if (c->inner) SUNLinSolFree(c->inner);
    if (c->S) SUNMatDestroy(c->S);
    if (c->rv) N_VDestroy(c->rv);
    delete c;
  }
  LS->content = nullptr;
  SUNLinSolFreeEmpty(LS);
  return 0;
}

}  // namespace

SUNLinearSolver make_schur_solver(const Ode& ode, SUNContext ctx) {
  auto* c = new SchurContent;
  c->m = static_cast<sunindextype>(ode.positions.size());
  c->pos.assign(ode.positions.begin(), ode.positions.end());
  c->vel.assign(ode.rates.begin(), ode.rates.end());
  // reduced bandwidths: the largest reduced-index distance of a coupling within the outer band
  const sunindextype ml = ode.lower_bandwidth(), mu = ode.upper_bandwidth();
  for (sunindextype i = 0; i < c->m; ++i)
    for (sunindextype j = 0; j < c->m; ++j) {
      const sunindextype d1 = c->vel[i] - c->vel[j], d2 = c->vel[i] - c->pos[j];
      const bool coupled = (d1 <= ml && -d1 <= mu) || (d2 <= ml && -d2 <= mu);
      if (!coupled) continue;
      if (i >= j) c->rml = std::max(c->rml, i - j);
      else c->rmu = std::max(c->rmu, j - i);
    }
  c->dense = c->m <= 96;
  c->Avx = Eigen::MatrixXd::Zero(c->rml + c->rmu + 1, c->m);
  c->Axv = Eigen::VectorXd::Zero(c->m);
  if (c->dense) c->Sd = Eigen::MatrixXd::Zero(c->m, c->m);
  c->rv = N_VNew_Serial(c->m, ctx);
  c->S = SUNBandMatrix(c->m, c->rmu, c->rml, ctx);
  c->inner = (c->rv && c->S) ? SUNLinSol_Band(c->rv, c->S, ctx) : nullptr;
  SUNLinearSolver LS = SUNLinSolNewEmpty(ctx);
  if (!LS || !c->inner) {
    if (LS) {
      LS->content = c;
      schur_free(LS);
    } else {
      if (c->inner) SUNLinSolFree(c->inner);
      if (c->S) SUNMatDestroy(c->S);
      if (c->rv) N_VDestroy(c->rv);
      delete c;
    }
    return nullptr;
  }
  LS->content = c;
  LS->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  LS->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
  LS->ops->initialize = [](SUNLinearSolver L) { return schur(L).dense ? 0 : SUNLinSolInitialize(schur(L).inner); };
  LS->ops->setup = schur_setup;
  LS->ops->solve = schur_solve;
  LS->ops->lastflag = [](SUNLinearSolver L) { return schur(L).last_flag; };
  LS->ops->free = schur_free;
  return LS;
}

}  // namespace detail
}  // namespace flexdyn
