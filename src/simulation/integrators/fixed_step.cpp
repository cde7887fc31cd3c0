// Fixed-step integrators: classical RK4 and implicit Newmark-beta (the seed's baselines), and
// generalized-alpha (Newmark with controllable high-frequency dissipation).
// Output at any time by cubic Hermite interpolation over the step that contains
// it; events located by linear interpolation of the event function over a step.
#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "ode.hpp"

namespace flexdyn {
namespace detail {
namespace {

/// Cubic Hermite interpolation of y on [t0, t1] from values and slopes at both ends.
Eigen::VectorXd hermite(double t, double t0, double t1, const Eigen::VectorXd& y0, const Eigen::VectorXd& f0,
                        const Eigen::VectorXd& y1, const Eigen::VectorXd& f1) {
  const double h = t1 - t0, s = (t - t0) / h;
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
  const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
  return h00 * y0 + h10 * h * f0 + h01 * y1 + h11 * h * f1;
}

/// The fixed-step method's name in messages.
const char* fixed_step_name(SimulationOptions::Method m) {
  switch (m) {
    case SimulationOptions::Method::RK4: return "RK4";
    case SimulationOptions::Method::GeneralizedAlpha: return "generalized-alpha";
    default: return "Newmark-beta";
  }
}

/// Newmark-beta (alpha_m = alpha_f = 0) and generalized-alpha (Chung and Hulbert's method in Arnold
/// and Bruls' form for ODEs, x'' = a(t, x, x')): with the auxiliary accelerations b,
///   (1 - alpha_m) b_{n+1} + alpha_m b_n = (1 - alpha_f) a_{n+1} + alpha_f a_n
///   x_{n+1} = x_n + h v_n + h^2 ((1/2 - beta) b_n + beta b_{n+1})
///   v_{n+1} = v_n + h ((1 - gamma) b_n + gamma b_{n+1}),   a_{n+1} = a(t_{n+1}, x_{n+1}, v_{n+1}),
/// solved for b_{n+1} by Newton with a frozen Jacobian (refreshed when the iteration stalls).
class Newmark {
  static constexpr int kSlowNewton = 4;  ///< iterations above which the next step gets a new Jacobian

 public:
  Newmark(Ode& ode, const SimulationOptions& opt, SimulationStats& stats)
      : ode_(ode), stats_(stats), name_(fixed_step_name(opt.method)) {
    m_ = static_cast<int>(ode.positions.size());
    if (opt.method == SimulationOptions::Method::GeneralizedAlpha) {
      const double r = opt.rho_infinity;
      alpha_m_ = (2 * r - 1) / (r + 1);
      alpha_f_ = r / (r + 1);
      gamma_ = 0.5 + alpha_f_ - alpha_m_;
      beta_ = 0.25 * (gamma_ + 0.5) * (gamma_ + 0.5);
    } else {
      beta_ = opt.newmark_beta;
      gamma_ = opt.newmark_gamma;
    }
  }
  /// One step from (t, y, f) to t + h; y and f are updated.
  void step(double t, double h, Eigen::VectorXd& y, Eigen::VectorXd& f) {
    Eigen::VectorXd x0(m_), v0(m_), a0(m_);
    for (int i = 0; i < m_; ++i) {
      x0[i] = y[ode_.positions[i]];
      v0[i] = y[ode_.rates[i]];
      a0[i] = f[ode_.rates[i]];
    }
    if (b_.size() != m_) b_ = b_prev_ = a0;  // the auxiliary accelerations start at the true ones
    // the residual, divided by 1 - alpha_f: c b - a(b) + (alpha_m b_n - alpha_f a_n) / (1 - alpha_f)
    const double c = (1 - alpha_m_) / (1 - alpha_f_);
    const Eigen::VectorXd r0 = (alpha_m_ * b_ - alpha_f_ * a0) / (1 - alpha_f_);
    // Newton starts from the linear extrapolation of the last two steps' b
    const Eigen::VectorXd guess = 2 * b_ - b_prev_;
    Eigen::VectorXd b = guess, yn = y, fn;
    for (int attempt = 0; attempt < 2; ++attempt) {
      if (!have_matrix_ || attempt == 1) factor(t + h, y, h, c);
      bool converged = false;
      // the update of positions and rates for the end-of-step auxiliary accelerations
      auto state_at = [&](const Eigen::VectorXd& acc) {
        const Eigen::VectorXd x = x0 + h * v0 + h * h * ((0.5 - beta_) * b_ + beta_ * acc);
        const Eigen::VectorXd v = v0 + h * ((1 - gamma_) * b_ + gamma_ * acc);
        for (int i = 0; i < m_; ++i) {
          yn[ode_.positions[i]] = x[i];
          yn[ode_.rates[i]] = v[i];
        }
        ode_.rhs(t + h, yn, fn);
      };
      int iterations = 0;
      for (int it = 0; it < 20; ++it) {
        ++iterations;
        state_at(b);
        ++stats_.rhs_evals;
        ++stats_.nonlinear_iterations;
        Eigen::VectorXd r(m_);
        for (int i = 0; i < m_; ++i) r[i] = c * b[i] - fn[ode_.rates[i]] + r0[i];
        const Eigen::VectorXd db = -lu_.solve(r);
        // converged: the state just evaluated (at b, before this last correction) is the step's end,
        // and f is its right-hand side (no extra evaluation at b + db)
        if (db.cwiseAbs().maxCoeff() <= 1e-10 * (1 + b.cwiseAbs().maxCoeff())) {
          converged = true;
          break;
        }
        b += db;
      }
      if (converged) {
        // a slow iteration means the frozen Jacobian has drifted: refresh it for the next step
        if (iterations > kSlowNewton) have_matrix_ = false;
        y = yn;
        f = fn;
        b_prev_ = b_;
        b_ = b;
        return;
      }
      ++stats_.nonlinear_convergence_failures;
      b = guess;
    }
    throw SimulationError(std::string(name_) + ": the Newton iteration did not converge at " +
                          state_summary(t + h, y) + " (step " + std::to_string(h) + " s; try a smaller step)");
  }

 private:
  /// Newton matrix c I - beta h^2 A_x - gamma h A_v of the auxiliary accelerations.
  void factor(double t, const Eigen::VectorXd& y, double h, double c) {
    const int N = ode_.size();
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(N, N);
    ode_.band_jacobian(t, y, [&](int i, int j, double v) { J(i, j) = v; });
    ++stats_.jacobian_evals;
    ++stats_.linear_setups;
    Eigen::MatrixXd M = c * Eigen::MatrixXd::Identity(m_, m_);
    for (int i = 0; i < m_; ++i)
      for (int j = 0; j < m_; ++j)
        M(i, j) -= beta_ * h * h * J(ode_.rates[i], ode_.positions[j]) + gamma_ * h * J(ode_.rates[i], ode_.rates[j]);
    lu_.compute(M);
    have_matrix_ = true;
  }

  Ode& ode_;
  SimulationStats& stats_;
  const char* name_;
  int m_ = 0;
  double beta_ = 0.25, gamma_ = 0.5, alpha_m_ = 0, alpha_f_ = 0;
  bool have_matrix_ = false;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::VectorXd b_, b_prev_;  ///< the auxiliary accelerations of the last two steps
};

/// A hybrid system's first root in the step [t0, t1] (false: none): located on the step's cubic
/// Hermite interpolant by the Illinois method to the times' resolution; the outputs before it
/// written, its roots recorded and ode.stop set.
bool first_root(Ode& ode, double t0, double t1, const Eigen::VectorXd& y0, const Eigen::VectorXd& f0,
                const Eigen::VectorXd& y1, const Eigen::VectorXd& f1, const Eigen::VectorXd& g0,
                const Eigen::VectorXd& g1, const OutputFn& out, const Eigen::VectorXd& t_out, Eigen::Index& k,
                std::vector<std::pair<double, int>>& events) {
  const int nev = static_cast<int>(g0.size());
  double t_first = t1;
  int first = -1;
  Eigen::VectorXd g(nev);
  for (int e = 0; e < nev; ++e) {
    if (!(g0[e] >= 0 && g1[e] < 0)) continue;  // a hybrid system stops where g falls through 0
    double a = t0, b = t1, ga = g0[e], gb = g1[e];
    int side = 0;
    for (int it = 0; it < 100 && b - a > kTimeResolution * (1 + std::abs(b)); ++it) {
      const double c = std::min(std::max(b - gb * (b - a) / (gb - ga), a), b);
      ode.events(c, hermite(c, t0, t1, y0, f0, y1, f1), g.data());
      if ((g[e] < 0) == (gb < 0)) {
        b = c;
        gb = g[e];
        if (side == -1) ga *= 0.5;
        side = -1;
      } else {
        a = c;
        ga = g[e];
        if (side == 1) gb *= 0.5;
        side = 1;
      }
    }
    if (b < t_first) {
      t_first = b;
      first = e;
    }
  }
  if (first < 0) return false;
  const Eigen::VectorXd y_root = hermite(t_first, t0, t1, y0, f0, y1, f1);
  for (; k < t_out.size() && t_out[k] < t_first; ++k) out(static_cast<int>(k), t_out[k], hermite(t_out[k], t0, t1, y0, f0, y1, f1));
  events.emplace_back(t_first, g1[first] > g0[first] ? first + 1 : -(first + 1));
  ode.stop.reached = true;
  ode.stop.t = t_first;
  ode.stop.y = y_root;
  if (ode.has_projection()) ode.project(t_first, ode.stop.y);
  return true;
}

/// The steps themselves; `t` is the time reached (for the error of a step that fails).
void run_fixed_steps(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
                     long nsteps, const OutputFn& out, std::vector<std::pair<double, int>>& events,
                     SimulationStats& stats, double& t) {
  const bool rk4 = opt.method == SimulationOptions::Method::RK4;
  const double t_end = t_out[t_out.size() - 1];
  const int nev = ode.locates_events(opt) ? ode.num_events() : 0;
  Eigen::VectorXd y = y0, f, y_prev, f_prev;
  t = t_out[0];
  ode.rhs(t, y, f);
  ++stats.rhs_evals;
  Eigen::VectorXd g(nev), g_prev(nev);
  if (nev) ode.events(t, y, g.data());
  Newmark newmark(ode, opt, stats);
  out(0, t, y);
  Eigen::Index k = 1;
  Eigen::VectorXd k2, k3, k4;
  for (long s = 0; s < nsteps; ++s) {
    const double h = std::min(opt.step, t_end - t);
    y_prev = y;
    f_prev = f;
    if (rk4) {
      ode.rhs(t + 0.5 * h, y + 0.5 * h * f, k2);
      ode.rhs(t + 0.5 * h, y + 0.5 * h * k2, k3);
      ode.rhs(t + h, y + h * k3, k4);
      y += h / 6 * (f + 2 * k2 + 2 * k3 + k4);
      if (ode.has_projection()) ode.project(t + h, y);
      ode.rhs(t + h, y, f);  // first stage of the next step, and the slope for dense output
      stats.rhs_evals += 4;
    } else {
      newmark.step(t, h, y, f);
    }
    ++stats.steps;
    const double t1 = (s + 1 == nsteps) ? t_end : t + h;
    if (nev) {
      g_prev = g;
      ode.events(t1, y, g.data());
      if (ode.stops_at_events() && first_root(ode, t, t1, y_prev, f_prev, y, f, g_prev, g, out, t_out, k, events))
        return;
      for (int e = 0; e < nev; ++e)
        if ((g_prev[e] < 0) != (g[e] < 0)) {
          const double te = t + h * g_prev[e] / (g_prev[e] - g[e]);
          events.emplace_back(te, g[e] > g_prev[e] ? e + 1 : -(e + 1));
        }
    }
    while (k < t_out.size() && t_out[k] <= t1 + 1e-12 * (1 + std::abs(t1))) {
      out(static_cast<int>(k), t_out[k],
          t_out[k] >= t1 ? y : hermite(t_out[k], t, t1, y_prev, f_prev, y, f));
      ++k;
    }
    t = t1;
  }
}

}  // namespace

void integrate_fixed_step(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out,
                          const SimulationOptions& opt, const OutputFn& out,
                          std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  const bool rk4 = opt.method == SimulationOptions::Method::RK4;
  if (!rk4 && (ode.positions.empty() || ode.has_projection()))
    throw ArgumentError(std::string(fixed_step_name(opt.method)) +
                        " needs a second-order system without projection; use rk4 or cvode");
  // check_request bounded the count by max_steps (and the step below the times' resolution);
  // at least one step, whatever the rounding
  const double count = std::ceil((t_out[t_out.size() - 1] - t_out[0]) / opt.step - 1e-9);
  if (!(count <= static_cast<double>(opt.max_steps)))
    throw SimulationError("fixed-step integration needs " + std::to_string(count) + " steps, more than max_steps = " +
                          std::to_string(opt.max_steps));
  const long nsteps = std::max(1L, static_cast<long>(count));
  double t = t_out[0];
  try {
    run_fixed_steps(ode, y0, t_out, opt, nsteps, out, events, stats, t);
  } catch (...) {
    std::rethrow_exception(failure_at(t, fixed_step_name(opt.method)));
  }
}

}  // namespace detail
}  // namespace flexdyn
