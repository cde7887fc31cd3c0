// simulate() of the compliant closed-link model (closed_chain/closed_link_dynamics.hpp): the link
// poses and rotors as a first-order system y = [q; v] (closed_chain/closed_link_data.hpp), the
// quaternions projected back to unit norm after every step, the Jacobian by coloured autodiff
// sweeps (sparse: the Newton systems go to KLU by default).
#include <algorithm>

#include "flexdyn/closed_chain/closed_link_dynamics.hpp"
#include "flexdyn/simulation/simulate.hpp"
#include "integrators/ode.hpp"

namespace flexdyn {
namespace detail {
namespace {

template <typename S>
void state_derivative(const ClosedLinkModel& m, const VectorX<S>& y, const ClosedLinkDataTpl<S>& d, VectorX<S>& f) {
  const int L = m.nlinks(), nr = m.nrotors, rates = 7 * L + nr;
  f.resize(y.size());
  for (int i = 1; i <= L; ++i) {
    const int b = 7 * (i - 1), c = rates + 6 * (i - 1);
    const S qw = y[b + 3], qx = y[b + 4], qy = y[b + 5], qz = y[b + 6];
    const S wx = y[c + 3], wy = y[c + 4], wz = y[c + 5];
    f.template segment<3>(b) = y.template segment<3>(c);
    f[b + 3] = S(0.5) * (-qx * wx - qy * wy - qz * wz);
    f[b + 4] = S(0.5) * (qw * wx + qy * wz - qz * wy);
    f[b + 5] = S(0.5) * (qw * wy + qz * wx - qx * wz);
    f[b + 6] = S(0.5) * (qw * wz + qx * wy - qy * wx);
    f.template segment<3>(c) = d.v_dot[i];
    f.template segment<3>(c + 3) = d.w_dot[i];
  }
  f.segment(7 * L, nr) = y.segment(rates + 6 * L, nr);
  f.segment(rates + 6 * L, nr) = d.theta_ddot;
}

class ClosedLinkOde : public ModelOde {
 public:
  ClosedLinkOde(const ClosedLinkModel& m, Controller* c) : m_(m), ctrl_(c), d_(m), dd_(m), nq_(m.nq()), nv_(m.nv()) {
    u_ = Eigen::VectorXd::Zero(m.ninputs);
    color_columns();
  }
  int size() const override { return nq_ + nv_; }
  int nq() const override { return nq_; }
  int nv() const override { return nv_; }
  int nu() const override { return m_.ninputs; }
  int lower_bandwidth() const override { return size() - 1; }
  int upper_bandwidth() const override { return size() - 1; }
  bool has_projection() const override { return true; }
  bool projection_optional() const override { return true; }
  void project(double, Eigen::VectorXd& y) override {
    for (int i = 0; i < m_.nlinks(); ++i) y.segment<4>(7 * i + 3).normalize();
  }

  void inputs(double t, const Eigen::VectorXd& y) override {
    q_ = y.head(nq_);
    v_ = y.tail(nv_);
    x_ = unpack_closed_link_state<double>(m_, q_, v_);
    controller_inputs(ctrl_, t, q_, v_, m_.ninputs, u_);
  }

  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& f) override {
    inputs(t, y);
    closed_link_dynamics<double>(m_, d_, x_, u_);
    state_derivative<double>(m_, y, d_, f);
    if (!f.allFinite()) {
      std::string link = "?";
      for (int i = 1; i <= m_.nlinks(); ++i)
        if (!d_.v_dot[i].allFinite() || !d_.w_dot[i].allFinite()) { link = m_.links[i].name; break; }
      throw SimulationError("the closed-link dynamics are not finite at " + state_summary(t, y) + ", link '" + link + "'");
    }
  }

  /// df/dy by forward-mode autodiff, one Dual sweep per column colour (compressed Jacobian).
  void band_jacobian(double t, const Eigen::VectorXd& y, const std::function<void(int, int, double)>& put) override {
    inputs(t, y);
    const Eigen::VectorXd u_fixed = u_;
    const int N = size();
    VectorX<Dual> yd(N), f, u;
    for (const Sweep& sw : sweeps_) {
      for (int k = 0; k < N; ++k) yd[k] = Dual(y[k], 0.0);
      for (int c : sw.seeds) yd[c] = Dual(y[c], 1.0);
      const VectorX<Dual> qd = yd.head(nq_), vd = yd.tail(nv_);
      const ClosedLinkStateTpl<Dual> x = unpack_closed_link_state<Dual>(m_, qd, vd);
      controller_inputs(ctrl_, t, qd, vd, u_fixed, u);
      closed_link_dynamics<Dual>(m_, dd_, x, u);
      state_derivative<Dual>(m_, yd, dd_, f);
      for (int row = 0; row < N; ++row) {
        const int col = sw.column_of_row[static_cast<std::size_t>(row)];
        if (col >= 0 && f[row].deriv() != 0.0) put(row, col, f[row].deriv());
      }
    }
  }
  long jacobian_nonzeros() const override { return nonzeros_; }


 private:
  /// One Dual sweep: the seeded columns and, per row, the column its derivative belongs to (-1: none).
  struct Sweep {
    std::vector<int> seeds, column_of_row;
  };

  /// The state splits into entities: a link (its 7 position and 6 rate entries) and a rotor (angle
  /// and rate). The rows of an entity depend only on the columns of itself and of its neighbours
  /// (links sharing a joint; a joint's rotor and its two links; a controller that feeds each rotor
  /// its own angle and rate). Entities at distance > 2 never share a row, so they share colours
  /// (greedy distance-2 colouring); a colour class takes one sweep per local column.
  void color_columns() {
    const int L = m_.nlinks(), nr = m_.nrotors, R0 = 7 * L + nr;
    std::vector<std::vector<int>> cols;
    for (int i = 1; i <= L; ++i) {
      std::vector<int> c;
      for (int k = 0; k < 7; ++k) c.push_back(7 * (i - 1) + k);
      for (int k = 0; k < 6; ++k) c.push_back(R0 + 6 * (i - 1) + k);
      cols.push_back(c);
    }
    for (int k = 0; k < nr; ++k) cols.push_back({7 * L + k, R0 + 6 * L + k});
    const int E = static_cast<int>(cols.size());
    std::vector<std::vector<int>> adj(static_cast<std::size_t>(E));
    auto connect = [&](int a, int b) {
      if (std::find(adj[a].begin(), adj[a].end(), b) == adj[a].end()) adj[a].push_back(b);
    };
    for (int e = 0; e < E; ++e) connect(e, e);
    auto link = [](int i) { return i - 1; };
    for (int j = 0; j < m_.njoints(); ++j) {
      const ClosedLinkJoint& jt = m_.joints[j];
      std::vector<int> ents;
      if (jt.ir != 0) ents.push_back(link(jt.ir));
      ents.push_back(link(jt.it));
      if (m_.rotor[j] >= 0) ents.push_back(L + m_.rotor[j]);
      for (int a : ents)
        for (int b : ents) connect(a, b);
    }
    std::vector<int> color(static_cast<std::size_t>(E), -1);
    int ncolors = 0;
    for (int e = 0; e < E; ++e) {
      std::vector<bool> used(static_cast<std::size_t>(E + 1), false);
      for (int g : adj[e])
        for (int f : adj[g])
          if (color[f] >= 0) used[color[f]] = true;
      int c = 0;
      while (used[c]) ++c;
      color[e] = c;
      ncolors = std::max(ncolors, c + 1);
    }
    nonzeros_ = 0;
    for (int e = 0; e < E; ++e)
      for (int f : adj[e]) nonzeros_ += static_cast<long>(cols[e].size() * cols[f].size());
    std::vector<int> entity_of_row(static_cast<std::size_t>(size()));
    for (int e = 0; e < E; ++e)
      for (int r : cols[e]) entity_of_row[r] = e;
    for (int c = 0; c < ncolors; ++c) {
      std::size_t width = 0;
      for (int e = 0; e < E; ++e)
        if (color[e] == c) width = std::max(width, cols[e].size());
      for (std::size_t l = 0; l < width; ++l) {
        Sweep sw;
        sw.column_of_row.assign(static_cast<std::size_t>(size()), -1);
        for (int e = 0; e < E; ++e)
          if (color[e] == c && l < cols[e].size()) sw.seeds.push_back(cols[e][l]);
        for (int r = 0; r < size(); ++r)
          for (int f : adj[entity_of_row[r]])
            if (color[f] == c && l < cols[f].size()) sw.column_of_row[r] = cols[f][l];
        sweeps_.push_back(std::move(sw));
      }
    }
  }

  const ClosedLinkModel& m_;
  Controller* ctrl_;
  ClosedLinkData d_;
  ClosedLinkDataTpl<Dual> dd_;
  int nq_, nv_;
  ClosedLinkState x_;
  std::vector<Sweep> sweeps_;
  long nonzeros_ = 0;
};

}  // namespace
}  // namespace detail

SimulationResult simulate(const ClosedLinkModel& m, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                          const Eigen::VectorXd& t_out, Controller* controller, const SimulationOptions& options) {
  const char* fn = "simulate";
  detail::check_controller(controller, &m, "ClosedLinkModel", fn);
  closed_link_state(m, q0, v0, fn);  // sizes, finiteness
  if (options.backlash_events)
    throw ArgumentError("simulate: backlash events are not available for closed-link models");
  detail::ClosedLinkOde ode(m, controller);
  SimulationOptions opt = options;
  if (opt.method == SimulationOptions::Method::Auto) opt.method = SimulationOptions::Method::CvodeBdf;  // docs/simulation.md
  const bool newton = opt.method == SimulationOptions::Method::CvodeBdf || opt.method == SimulationOptions::Method::Dirk;
  if (opt.linear_solver == SimulationOptions::LinearSolver::ReducedBand)  // the default: no 2nd-order split here
    opt.linear_solver = opt.jacobian == SimulationOptions::Jacobian::Autodiff && newton
                            ? SimulationOptions::LinearSolver::Sparse
                            : SimulationOptions::LinearSolver::Dense;
  Eigen::VectorXd y0(ode.size());
  y0 << q0, v0;
  return detail::run_simulation(ode, y0, t_out, opt, fn);
}

SimulationResult simulate(const ClosedLinkModel& m, const ClosedLinkState& x0, const Eigen::VectorXd& t_out,
                          Controller* controller, const SimulationOptions& options) {
  Eigen::VectorXd q0, v0;
  pack_closed_link_state(m, x0, q0, v0);
  return simulate(m, q0, v0, t_out, controller, options);
}

}  // namespace flexdyn
