// What simulate()'s method "auto" runs (integrators/ode.hpp: choose_method; the rule is
// documented in docs/simulation.md#auto).
//
// The spectrum of J = df/dy at the start, by power iteration on the autodiff Jacobian (O(n) per
// iteration, one Jacobian evaluation): its radius rho, and the damping ratio zeta of the dominant
// mode from the two-term recurrence J^2 u = a J u + b u that a complex pair lambda, conj(lambda)
// satisfies (a = 2 Re lambda, b = -|lambda|^2). Then, in right-hand-side evaluations over the span T:
//   explicit (ARKODE's Dormand-Prince 5(4)): bounded by stability, h <= 3.3 / rho:
//       cost_e = 6 rho T / 3.3
//   implicit: about N_i = 100 (1e-4 / rtol)^(1/4) steps of ~16 evaluations (an ESDIRK's stages
//   and Newton iterations), and ~8 Jacobians of c_J evaluations each (c_J: two per autodiff sweep):
//       cost_i = 16 N_i + 8 c_J
// explicit when cost_e <= cost_i; else implicit: the L-stable ESDIRK (dirk) when the dominant mode
// is lightly damped (zeta < 0.3: BDF above order 2 is unstable near the imaginary axis and CVODE
// then crawls), CVODE's BDF when it is well damped or real.
#include <Eigen/SparseCore>
#include <cmath>
#include <sstream>

#include "ode.hpp"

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
  double log_growth = 0;
  const int iterations = 60, counted = 20;
  for (int k = 0; k < iterations; ++k) {
    w = J * u;
    const double g = w.norm();
    if (!(g > 0) || !std::isfinite(g)) return s;  // J = 0 (or not finite): no stiffness to speak of
    if (k >= iterations - counted) log_growth += std::log(g);
    u = w / g;
  }
  s.radius = std::exp(log_growth / counted);
  // the dominant pair: least squares of J^2 u = a J u + b u
  const Eigen::VectorXd u1 = J * u, u2 = J * u1;
  Eigen::Matrix2d A;
  A << u1.dot(u1), u1.dot(u), u.dot(u1), u.dot(u);
  const Eigen::Vector2d rhs(u2.dot(u1), u2.dot(u));
  const Eigen::Vector2d ab = A.fullPivLu().solve(rhs);
  const double a = ab[0], b = ab[1], disc = a * a + 4 * b;
  if (std::isfinite(disc) && disc < 0 && b < 0) {  // complex pair: lambda = a / 2 +- i sqrt(-disc) / 2
    const double modulus = std::sqrt(-b);
    s.damping = std::max(-1.0, std::min(1.0, -0.5 * a / modulus));
  } else {
    s.damping = 1;  // a real dominant eigenvalue (sign aside: an unstable real mode is not oscillatory either)
  }
  return s;
}

std::string number(double x) {
  std::ostringstream os;
  os.precision(3);
  os << x;
  return os.str();
}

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
  const double implicit_steps = 100 * std::pow(1e-4 / opt.rtol, 0.25);
  const double cost_implicit = 16 * implicit_steps + 8 * 2.0 * static_cast<double>(s.sweeps);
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
  return c;
}

}  // namespace detail
}  // namespace flexdyn
