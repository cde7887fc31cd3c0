// The integrator dispatch, the request checks, and the loop every model's simulate() shares
// (integrators/ode.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "ode.hpp"
#include "../../numerics/number_text.hpp"

namespace flexdyn {
namespace detail {

std::string state_summary(double t, const Eigen::VectorXd& y) {
  std::ostringstream os;
  os << "t = " << t << " s, max |y| = " << (y.size() ? y.cwiseAbs().maxCoeff() : 0.0);
  if (!y.allFinite()) os << " (the state has non-finite entries)";
  return os.str();
}

std::exception_ptr failure_at(double t, const char* integrator) {
  try {
    throw;
  } catch (const ControllerFailure& c) {
    return c.original;
  } catch (const SimulationError&) {
    return std::current_exception();
  } catch (const Error& e) {
    std::ostringstream os;
    os << integrator << " failed at t = " << t << " s: the model could not be evaluated at the state the integration "
       << "reached (" << e.what() << ")";
    return std::make_exception_ptr(SimulationError(os.str()));
  } catch (...) {
    return std::current_exception();
  }
}

namespace {
using detail::number;
}  // namespace

void check_reached(const char* integrator, double t, double tout, const Eigen::Ref<const Eigen::VectorXd>& y) {
  if (std::abs(t - tout) <= 1e-9 * (1 + std::abs(tout)) && y.allFinite()) return;
  std::ostringstream os;
  os << integrator << " returned at " << state_summary(t, y) << " for the output time " << tout
     << " s without reaching it with a finite state (the state overflowed)";
  throw SimulationError(os.str());
}

void check_rate_scale(const char* integrator, Ode& ode, const Eigen::VectorXd& t_out, const Eigen::VectorXd& y0,
                      const Eigen::VectorXd& atol, double rtol) {
  Eigen::VectorXd f(y0.size());
  try {
    ode.rhs(t_out[0], y0, f);
  } catch (...) {
    std::rethrow_exception(failure_at(t_out[0], integrator));
  }
  const double span = std::abs(t_out[t_out.size() - 1] - t_out[0]);
  double worst = 0;
  Eigen::Index at = 0;
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const double w = std::abs(f[i]) * span / (rtol * std::abs(y0[i]) + atol[i]);
    if (!(w <= worst)) worst = w, at = i;  // NaN is the worst
  }
  if (worst <= kMaxWeightedRate) return;
  std::ostringstream os;
  os << integrator << " cannot start at " << state_summary(t_out[0], y0) << ": the state rate is too large for its "
     << "error control (rate " << f[at] << " of state " << at << ", times the interval of " << span
     << " s over its tolerance: " << worst << ", beyond the " << kMaxWeightedRate
     << " its weighted norms carry without overflowing); the inputs or the model's magnitudes are too large";
  throw SimulationError(os.str());
}

void central_difference_jacobian(Ode& ode, double t, const Eigen::VectorXd& y,
                                 const std::function<void(int, int, double)>& put) {
  Eigen::VectorXd yp = y, fp, fm;
  for (int c = 0; c < ode.size(); ++c) {
    const double h = 1e-7 * (1.0 + std::abs(y[c]));
    yp[c] = y[c] + h;
    ode.rhs(t, yp, fp);
    yp[c] = y[c] - h;
    ode.rhs(t, yp, fm);
    yp[c] = y[c];
    for (int r = 0; r < ode.size(); ++r) {
      const double v = (fp[r] - fm[r]) / (2 * h);
      if (v != 0.0) put(r, c, v);
    }
  }
}

void check_request(const Eigen::VectorXd& t_out, const SimulationOptions& opt, const char* fn) {
  const std::string f(fn);
  if (t_out.size() < 2) throw ArgumentError(f + ": t_out needs the start time and at least one output time");
  for (Eigen::Index k = 0; k < t_out.size(); ++k)
    if (!std::isfinite(t_out[k]))
      throw ArgumentError(f + ": output times must be finite (t_out[" + std::to_string(k) + "] = " + number(t_out[k]) +
                          ")");
  for (Eigen::Index k = 1; k < t_out.size(); ++k) {
    const double a = t_out[k - 1], b = t_out[k];
    if (!(b > a))
      throw ArgumentError(f + ": output times must increase strictly (t_out[" + std::to_string(k) + "] = " +
                          number(b) + " after " + number(a) + ")");
    if (!(b - a > kTimeResolution * std::max(std::abs(a), std::abs(b))))
      throw ArgumentError(f + ": output times t_out[" + std::to_string(k - 1) + "] = " + number(a) + " and t_out[" +
                          std::to_string(k) + "] = " + number(b) + " are closer than " + number(kTimeResolution) +
                          " of their magnitude: no integrator can step between them in double precision");
  }
  auto positive = [&f](double x, const char* name) {
    if (!(x > 0) || !std::isfinite(x))
      throw ArgumentError(f + ": " + name + " must be a positive finite number, got " + number(x));
  };
  positive(opt.rtol, "rtol");
  positive(opt.atol, "atol");
  if (!std::isfinite(opt.rate_atol))
    throw ArgumentError(f + ": rate_atol must be finite (a negative value means: the same as atol), got " +
                        number(opt.rate_atol));
  if (!(opt.max_step >= 0) || !std::isfinite(opt.max_step))
    throw ArgumentError(f + ": max_step must be >= 0 and finite (0: no limit), got " + number(opt.max_step));
  if (opt.max_steps <= 0) throw ArgumentError(f + ": max_steps must be > 0, got " + std::to_string(opt.max_steps));
  if (!(opt.tool_tolerance >= 0) || !std::isfinite(opt.tool_tolerance))
    throw ArgumentError(f + ": tool_tolerance must be >= 0 and finite (m; 0: off), got " + number(opt.tool_tolerance));
  if (!(opt.tool_rate_scale >= 0) || !std::isfinite(opt.tool_rate_scale))
    throw ArgumentError(f + ": tool_rate_scale must be >= 0 and finite (1/s; 0: automatic), got " +
                        number(opt.tool_rate_scale));
  for (const Eigen::VectorXd* a : {&opt.atol_q, &opt.atol_v})
    for (Eigen::Index i = 0; i < a->size(); ++i)
      if (!((*a)[i] > 0) || !std::isfinite((*a)[i]))
        throw ArgumentError(f + ": " + (a == &opt.atol_q ? "atol_q[" : "atol_v[") + std::to_string(i) +
                            "] must be a positive finite number, got " + number((*a)[i]));
  if (opt.max_order < 0 || opt.max_order > 5)
    throw ArgumentError(f + ": max_order must be 1..5 (CVODE's BDF orders; 0: up to 5), got " +
                        std::to_string(opt.max_order));
  using M = SimulationOptions::Method;
  const bool adaptive = opt.method == M::CvodeBdf || opt.method == M::IdaBdf || opt.method == M::Erk ||
                        opt.method == M::Dirk || opt.method == M::Auto;
  if (adaptive) return;
  positive(opt.step, "the fixed step (step)");
  const double span = t_out[t_out.size() - 1] - t_out[0];
  const double scale = std::max(std::abs(t_out[0]), std::abs(t_out[t_out.size() - 1]));
  if (!(opt.step > kTimeResolution * scale))
    throw ArgumentError(f + ": the fixed step " + number(opt.step) + " s is below the resolution of the times (" +
                        number(kTimeResolution) + " of " + number(scale) + " s)");
  if (!(span / opt.step <= static_cast<double>(opt.max_steps)))
    throw ArgumentError(f + ": t_out[0] = " + number(t_out[0]) + " to " + number(t_out[t_out.size() - 1]) +
                        " s in steps of " + number(opt.step) + " s needs " + number(std::ceil(span / opt.step)) +
                        " steps, more than max_steps = " + std::to_string(opt.max_steps));
  if (opt.method == SimulationOptions::Method::NewmarkBeta &&
      (!std::isfinite(opt.newmark_beta) || !std::isfinite(opt.newmark_gamma) || opt.newmark_beta < 0 ||
       opt.newmark_gamma < 0))
    throw ArgumentError(f + ": newmark_beta and newmark_gamma must be finite and >= 0, got " +
                        number(opt.newmark_beta) + " and " + number(opt.newmark_gamma));
  if (opt.method == SimulationOptions::Method::GeneralizedAlpha && !(opt.rho_infinity >= 0 && opt.rho_infinity <= 1))
    throw ArgumentError(f + ": rho_infinity (generalized-alpha) must be in [0, 1], got " + number(opt.rho_infinity));
}

void integrate(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
               const OutputFn& out, std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  if (opt.method == SimulationOptions::Method::IdaBdf && ode.has_projection())
    throw ArgumentError("IDA cannot project this system back onto its invariants (unit quaternions, closed loops); "
                        "use cvode or rk4");
  using M = SimulationOptions::Method;
  const auto t0 = std::chrono::steady_clock::now();
  SimulationOptions run = opt;
  if (opt.method == M::Auto) {
    const MethodChoice choice = choose_method(ode, y0, t_out, opt);
    run = choice.options;
    stats.method_reason = choice.reason;
    stats.spectral_radius = choice.spectral_radius;
    stats.damping_ratio = choice.damping_ratio;
  }
  stats.method = to_string(run.method);
  if (run.method == M::Erk || run.method == M::Dirk) stats.method += " " + arkode_table_name(run);
  // the caller's output hook (a progress display) after every output written
  const OutputFn out_hooked = [&out, &opt](int k, double t, const Eigen::VectorXd& y) {
    out(k, t, y);
    opt.on_output(t);
  };
  const OutputFn& output = opt.on_output ? out_hooked : out;
  with_controller_errors([&] {
    switch (run.method) {
      case M::CvodeBdf: integrate_cvode(ode, y0, t_out, run, output, events, stats); break;
      case M::IdaBdf: integrate_ida(ode, y0, t_out, run, output, events, stats); break;
      case M::Erk:
      case M::Dirk: integrate_arkode(ode, y0, t_out, run, output, events, stats); break;
      case M::RK4:
      case M::NewmarkBeta:
      case M::GeneralizedAlpha: integrate_fixed_step(ode, y0, t_out, run, output, events, stats); break;
      case M::Auto: throw SimulationError("simulate: method auto did not resolve to an integrator");
    }
  });
  stats.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void refuse_tool_tolerance(const char* fn) {
  throw ArgumentError(std::string(fn) + ": tool_tolerance needs a robot with a tool frame (CompliantModel, "
                      "SmallDeformationModel); give atol_q and atol_v instead");
}

bool check_state_tolerances(const SimulationOptions& opt, int nq, int nv, const char* fn) {
  if (opt.atol_q.size() == 0 && opt.atol_v.size() == 0) return false;
  if (opt.atol_q.size() != nq || opt.atol_v.size() != nv)
    throw ArgumentError(std::string(fn) + ": atol_q and atol_v need the model's " + std::to_string(nq) + " and " +
                        std::to_string(nv) + " entries (got " + std::to_string(opt.atol_q.size()) + " and " +
                        std::to_string(opt.atol_v.size()) + ")");
  return true;
}

constexpr double kToolToleranceSafety = 0.1;

/// The per-entry absolute tolerances (ode.abs_tol) and the rtol a request implies: tool_tolerance
/// (lever arms of the tool at y0), or atol_q / atol_v.
void apply_tolerances(ModelOde& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, SimulationOptions& opt,
                      const char* fn) {
  const double span = t_out[t_out.size() - 1] - t_out[0];
  const std::string f(fn);
  if (opt.tool_tolerance > 0) {
    Eigen::VectorXd lq, lv;
    if (!ode.tool_levers(y0, opt.tool_frame, lq, lv)) refuse_tool_tolerance(fn);
    const double reach = std::max(lq.size() ? lq.maxCoeff() : 0.0, lv.size() ? lv.maxCoeff() : 0.0);
    if (!(reach > 0))
      throw ArgumentError(f + ": tool_tolerance: the tool frame '" + opt.tool_frame + "' does not move with the state");
    // an entry that hardly moves the tool (a rotation about the tool's own axis) still moves the
    // dynamics: its lever is counted as at least 1e-3 of the reach
    const double floor = 1e-3 * reach;
    // the integrators' tolerances are local: a tenth of the request keeps the global tool error
    // below it (docs/simulation.md#tolerances)
    const double tol = kToolToleranceSafety * opt.tool_tolerance;
    const Eigen::VectorXd tq = tol / lq.array().max(floor);
    // a rate error held over the simulated span moves the tool by that much
    const double rate_scale = opt.tool_rate_scale > 0 ? opt.tool_rate_scale : 1 / span;
    const Eigen::VectorXd tv = rate_scale * tol / lv.array().max(floor);
    ode.abs_tol = ode.map_tolerances(tq, tv);
    opt.rtol = tol / reach;
    return;
  }
  if (!check_state_tolerances(opt, ode.nq(), ode.nv(), fn)) return;
  ode.abs_tol = ode.map_tolerances(opt.atol_q, opt.atol_v);
}

SimulationResult run_simulation(ModelOde& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out,
                                const SimulationOptions& request, const char* fn) {
  check_request(t_out, request, fn);
  SimulationOptions opt = request;
  apply_tolerances(ode, y0, t_out, opt, fn);
  SimulationResult res;
  const Eigen::Index K = t_out.size();
  res.t = t_out;
  // rows written contiguously (the results are column-major: one transposing copy at the end)
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor q_rows(K, ode.nq()), v_rows(K, ode.nv()), u_rows(K, ode.nu());
  Eigen::VectorXd q(ode.nq()), v(ode.nv()), u(ode.nu());
  std::vector<bool> written(static_cast<std::size_t>(K), false);
  auto out = [&](int k, double t, const Eigen::VectorXd& y) {
    ode.output(t, y, q, v, u);
    q_rows.row(k) = q.transpose();
    v_rows.row(k) = v.transpose();
    u_rows.row(k) = u.transpose();
    written[static_cast<std::size_t>(k)] = true;
  };
  std::vector<std::pair<double, int>> events;
  integrate(ode, y0, t_out, opt, out, events, res.stats);
  res.q = q_rows;
  res.v = v_rows;
  res.u = u_rows;
  const auto missing = std::find(written.begin(), written.end(), false);
  if (missing != written.end())  // an integrator that returns without writing a row is a bug, not a result
    throw SimulationError(std::string(fn) + ": the integrator returned without the output at t_out[" +
                          std::to_string(missing - written.begin()) + "]");
  for (const auto& e : events) res.events.push_back(ode.event(e.first, std::abs(e.second) - 1, e.second > 0));
  return res;
}

void check_controller(const Controller* c, const void* model, const char* model_kind, const char* fn) {
  if (c && c->model() && (c->model() != model || std::string(c->model_kind()) != model_kind))
    throw ArgumentError(std::string(fn) + ": the controller was made for another model; make it for this " +
                        model_kind + " (e.g. PDController(model, trajectory))");
}

void controller_inputs(Controller* c, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, int nu,
                       Eigen::VectorXd& u) {
  if (!c) {
    u.setZero(nu);
    return;
  }
  try {
    c->compute(t, q, v, u);
  } catch (...) {
    throw ControllerFailure{std::current_exception()};
  }
  if (u.size() != nu || !u.allFinite())
    throw SimulationError("the controller returned " + std::to_string(u.size()) + " inputs" +
                          (u.allFinite() ? "" : " with non-finite entries") + " at t = " + std::to_string(t) +
                          " s (expected " + std::to_string(nu) + " finite values)");
}

void controller_inputs(Controller* c, double t, const VectorX<Dual>& q, const VectorX<Dual>& v,
                       const Eigen::VectorXd& u_fixed, VectorX<Dual>& u) {
  if (!c || !c->differentiable()) {
    u = u_fixed.cast<Dual>();
    return;
  }
  try {
    c->compute(t, q, v, u);
  } catch (...) {
    throw ControllerFailure{std::current_exception()};
  }
}

}  // namespace detail
}  // namespace flexdyn
