// What simulate()'s method "auto" runs (integrators/ode.hpp: choose_method; the rule is
// documented in docs/simulation.md#auto).
//
// The spectrum of J = df/dy at the start (one autodiff Jacobian evaluation, O(n) per product):
// 30 power iterations, then a 12-dimensional Krylov space (Arnoldi) whose largest Ritz value gives
// the radius rho and the damping ratio zeta = -Re lambda / |lambda| of the dominant mode. Then, in right-hand-side evaluations over the span T:
//   explicit (ARKODE's Dormand-Prince 5(4)): bounded by stability, h <= 3.3 / rho:
//       cost_e = 6 rho T / 3.3
//   implicit: about N_i = 100 (1e-4 / rtol)^(1/4) steps of ~16 evaluations (an ESDIRK's stages
//   and Newton iterations), and ~8 Jacobians of c_J evaluations each (c_J: two per autodiff sweep):
//       cost_i = 16 N_i + 8 c_J
//   with backlash contacts (the system has gaps), 8 N_i steps and a Jacobian every 4 of them (the
//   seed arm with Hertz backlash: 8x the steps and 20x the Jacobians of the arm without)
// explicit when cost_e <= cost_i; else implicit: the L-stable ESDIRK (dirk) when the dominant mode
// is lightly damped (zeta < 0.3: BDF above order 2 is unstable near the imaginary axis and CVODE
// then crawls), CVODE's BDF when it is well damped or real.
#include <Eigen/Eigenvalues>
#include <complex>
#include <Eigen/SparseCore>
#include <cmath>
#include <sstream>

#include "ode.hpp"
#include "../../numerics/number_text.hpp"

namespace flexdyn {
namespace detail {
namespace {

struct Spectrum {
  double radius = 0;   ///< |lambda| of the dominant eigenvalue(s)
  double damping = 1;  ///< zeta = -Re lambda / |lambda| of the dominant mode (1: real, decaying)
  long sweeps = 0;     ///< autodiff sweeps of one Jacobian (the colours of its band)
};

Spectrum dominant_mode(Ode& ode, double t0, const Eigen::VectorXd& y0) {
  const int n = ode.size();
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(ode.jacobian_nonzeros()));
  ode.band_jacobian(t0, y0, [&](int i, int j, double v) { entries.emplace_back(i, j, v); });
  Eigen::SparseMatrix<double, Eigen::RowMajor> J(n, n);
  J.setFromTriplets(entries.begin(), entries.end());
  Spectrum s;
  s.sweeps = std::min<long>(n, ode.lower_bandwidth() + ode.upper_bandwidth() + 1);
  // a fixed start that is not orthogonal to any mode in practice
  Eigen::VectorXd u(n), w(n);
  for (int i = 0; i < n; ++i) u[i] = 1.0 + 0.37 * std::sin(1.3 * i + 0.7);
  u.normalize();
  // power iterations damp the slow modes out of u; a Krylov space from there (Arnoldi) resolves
  // the dominant cluster, which is often several nearly equal pairs (a link's three
  // translations on one isotropic spring), where a plain power iteration only beats
  for (int k = 0; k < 30; ++k) {
    w = J * u;
    const double g = w.norm();
    if (!(g > 0) || !std::isfinite(g)) return s;  // J = 0 (or not finite): no stiffness to speak of
    u = w / g;
  }
  const int m = std::min(n, 12);
  Eigen::MatrixXd V(n, m + 1), H = Eigen::MatrixXd::Zero(m + 1, m);
  V.col(0) = u;
  int dim = m;
  for (int j = 0; j < m; ++j) {
    w = J * V.col(j);
    for (int i = 0; i <= j; ++i) {  // modified Gram-Schmidt
      H(i, j) = V.col(i).dot(w);
      w -= H(i, j) * V.col(i);
    }
    H(j + 1, j) = w.norm();
    if (!(H(j + 1, j) > 1e-12 * H.col(j).head(j + 1).norm())) {  // an invariant subspace: exact Ritz values
      dim = j + 1;
      break;
    }
    V.col(j + 1) = w / H(j + 1, j);
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(dim, dim), false);
  std::complex<double> top(0, 0);
  for (int i = 0; i < dim; ++i)
    if (std::abs(es.eigenvalues()[i]) > std::abs(top)) top = es.eigenvalues()[i];
  s.radius = std::abs(top);
  if (!(s.radius > 0) || !std::isfinite(s.radius)) {
    s.radius = 0;
    return s;
  }
  // zeta = -Re / |lambda| of the dominant pair; a real dominant eigenvalue is not oscillatory (1)
  s.damping = std::abs(top.imag()) > 1e-9 * s.radius ? std::max(-1.0, std::min(1.0, -top.real() / s.radius)) : 1.0;
  return s;
}

using detail::number;

}  // namespace

MethodChoice choose_method(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out,
                           const SimulationOptions& opt) {
  using M = SimulationOptions::Method;
  MethodChoice c{opt, ""};
  const double t0 = t_out[0], span = t_out[t_out.size() - 1] - t_out[0];
  Spectrum s;
  try {
    s = dominant_mode(ode, t0, y0);
  } catch (...) {
    std::rethrow_exception(failure_at(t0, "simulate (method auto)"));
  }
  const double cost_explicit = 6 * s.radius * span / 3.3;
  const bool contacts = ode.num_events() > 0;  // backlash gaps: the stiffness jumps where the teeth meet
  double implicit_steps = 100 * std::pow(1e-4 / opt.rtol, 0.25), jacobians = 8;
  if (contacts) {  // each contact change stalls the Newton iteration: ~8x the steps, a Jacobian every 4
    implicit_steps *= 8;
    jacobians = implicit_steps / 4;
  }
  const double cost_implicit = 16 * implicit_steps + jacobians * 2.0 * static_cast<double>(s.sweeps);
  std::ostringstream why;
  why << "spectral radius " << number(s.radius) << " 1/s (" << number(s.radius / (2 * M_PI)) << " Hz), damping ratio "
      << number(s.damping) << "; over " << number(span) << " s at rtol " << number(opt.rtol)
      << " an explicit method needs ~" << number(cost_explicit) << " right-hand sides, an implicit one ~"
      << number(cost_implicit) << ": ";
  const bool projected = ode.has_projection() && !ode.projection_optional();
  if (projected) {  // ARKODE cannot project onto drifting constraints
    c.options.method = M::CvodeBdf;
    why << "cvode (the system is projected onto constraints, which only CVODE does)";
  } else if (cost_explicit <= cost_implicit) {
    c.options.method = M::Erk;
    c.options.table = "";
    why << "erk (not stiff at this accuracy)";
  } else if (s.damping < 0.3) {
    c.options.method = M::Dirk;
    c.options.table = "";
    why << "dirk (stiff, lightly damped: an L-stable ESDIRK)";
  } else {
    c.options.method = M::CvodeBdf;
    why << "cvode (stiff, well damped: BDF)";
  }
  c.reason = why.str();
  c.spectral_radius = s.radius;
  c.damping_ratio = s.damping;
  return c;
}

}  // namespace detail
}  // namespace flexdyn
