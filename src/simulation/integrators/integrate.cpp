// The integrator dispatch, the request checks, and the loop every model's simulate() shares
// (integrators/ode.hpp).
#include <chrono>
#include <cmath>
#include <sstream>

#include "ode.hpp"

namespace flexdyn {
namespace detail {

std::string state_summary(double t, const Eigen::VectorXd& y) {
  std::ostringstream os;
  os << "t = " << t << " s, max |y| = " << (y.size() ? y.cwiseAbs().maxCoeff() : 0.0);
  if (!y.allFinite()) os << " (the state has non-finite entries)";
  return os.str();
}

void check_request(const Eigen::VectorXd& t_out, const SimulationOptions& opt, const char* fn) {
  const std::string f(fn);
  if (t_out.size() < 2) throw ArgumentError(f + ": t_out needs the start time and at least one output time");
  for (Eigen::Index k = 1; k < t_out.size(); ++k)
    if (!(t_out[k] > t_out[k - 1]))
      throw ArgumentError(f + ": output times must increase strictly (t_out[" + std::to_string(k) + "] = " +
                          std::to_string(t_out[k]) + ")");
  if (!t_out.allFinite()) throw ArgumentError(f + ": output times must be finite");
  const bool adaptive = opt.method == SimulationOptions::Method::CvodeBdf || opt.method == SimulationOptions::Method::IdaBdf;
  if (!adaptive && !(opt.step > 0))
    throw ArgumentError(f + ": the fixed step must be > 0, got " + std::to_string(opt.step));
  if (!(opt.rtol > 0) || !(opt.atol > 0)) throw ArgumentError(f + ": rtol and atol must be > 0");
  if (opt.max_steps <= 0) throw ArgumentError(f + ": max_steps must be > 0, got " + std::to_string(opt.max_steps));
}

void integrate(Ode& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out, const SimulationOptions& opt,
               const OutputFn& out, std::vector<std::pair<double, int>>& events, SimulationStats& stats) {
  if (opt.method == SimulationOptions::Method::IdaBdf && ode.has_projection())
    throw ArgumentError("IDA cannot project this system back onto its invariants (unit quaternions, closed loops); "
                        "use cvode or rk4");
  const auto t0 = std::chrono::steady_clock::now();
  if (opt.method == SimulationOptions::Method::CvodeBdf) integrate_cvode(ode, y0, t_out, opt, out, events, stats);
  else if (opt.method == SimulationOptions::Method::IdaBdf) integrate_ida(ode, y0, t_out, opt, out, events, stats);
  else integrate_fixed_step(ode, y0, t_out, opt, out, events, stats);
  stats.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

SimulationResult run_simulation(ModelOde& ode, const Eigen::VectorXd& y0, const Eigen::VectorXd& t_out,
                                const SimulationOptions& opt, const char* fn) {
  check_request(t_out, opt, fn);
  SimulationResult res;
  const Eigen::Index K = t_out.size();
  res.t = t_out;
  res.q.resize(K, ode.nq());
  res.v.resize(K, ode.nv());
  res.u.resize(K, ode.nu());
  Eigen::VectorXd q(ode.nq()), v(ode.nv()), u(ode.nu());
  auto out = [&](int k, double t, const Eigen::VectorXd& y) {
    ode.output(t, y, q, v, u);
    res.q.row(k) = q.transpose();
    res.v.row(k) = v.transpose();
    res.u.row(k) = u.transpose();
  };
  std::vector<std::pair<double, int>> events;
  integrate(ode, y0, t_out, opt, out, events, res.stats);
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
  c->compute(t, q, v, u);
  if (u.size() != nu || !u.allFinite())
    throw SimulationError("the controller returned " + std::to_string(u.size()) + " inputs" +
                          (u.allFinite() ? "" : " with non-finite entries") + " at t = " + std::to_string(t) +
                          " s (expected " + std::to_string(nu) + " finite values)");
}

void controller_inputs(Controller* c, double t, const VectorX<Dual>& q, const VectorX<Dual>& v,
                       const Eigen::VectorXd& u_fixed, VectorX<Dual>& u) {
  if (c && c->differentiable()) c->compute(t, q, v, u);
  else u = u_fixed.cast<Dual>();
}

}  // namespace detail
}  // namespace flexdyn
