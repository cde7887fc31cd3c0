// simulate() for the compliant closed-link model and simulate_rigid_loop().
#include "flexdyn/simulation/closed_link_simulation.hpp"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <chrono>

#include "flexdyn/algorithm/rnea.hpp"

#include "integrators/ode.hpp"

namespace flexdyn {

namespace {

template <typename S>
ClosedLinkStateTpl<S> unpack(const ClosedLinkModel& m, const VectorX<S>& y) {
  ClosedLinkStateTpl<S> x(m);
  const int L = m.nlinks(), nr = m.nrotors, rates = 7 * L + nr;
  for (int i = 1; i <= L; ++i) {
    const int b = 7 * (i - 1);
    x.r[i] = y.template segment<3>(b);
    Eigen::Quaternion<S> q(y[b + 3], y[b + 4], y[b + 5], y[b + 6]);
    q.normalize();
    x.R[i] = q.toRotationMatrix();
    x.v[i] = y.template segment<3>(rates + 6 * (i - 1));
    x.w[i] = y.template segment<3>(rates + 6 * (i - 1) + 3);
  }
  x.theta = y.segment(7 * L, nr);
  x.theta_dot = y.segment(rates + 6 * L, nr);
  return x;
}

/// y' from the state y and the accelerations: r' = v, quaternion' = 1/2 q (0, w) (9.6), theta' = theta_dot.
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

}  // namespace

int closed_link_state_size(const ClosedLinkModel& m) { return 13 * m.nlinks() + 2 * m.nrotors; }

Eigen::VectorXd pack_closed_link_state(const ClosedLinkModel& m, const ClosedLinkState& x) {
  const int L = m.nlinks(), nr = m.nrotors, rates = 7 * L + nr;
  if (static_cast<int>(x.r.size()) != L + 1 || x.theta.size() != nr || x.theta_dot.size() != nr)
    throw ArgumentError("pack_closed_link_state: the state does not match the model (" + std::to_string(L) +
                        " links, " + std::to_string(nr) + " rotors)");
  Eigen::VectorXd y(closed_link_state_size(m));
  for (int i = 1; i <= L; ++i) {
    const int b = 7 * (i - 1);
    const Eigen::Quaterniond q(x.R[i]);
    y.segment<3>(b) = x.r[i];
    y.segment<4>(b + 3) << q.w(), q.x(), q.y(), q.z();
    y.segment<3>(rates + 6 * (i - 1)) = x.v[i];
    y.segment<3>(rates + 6 * (i - 1) + 3) = x.w[i];
  }
  y.segment(7 * L, nr) = x.theta;
  y.segment(rates + 6 * L, nr) = x.theta_dot;
  return y;
}

ClosedLinkState unpack_closed_link_state(const ClosedLinkModel& m, const Eigen::VectorXd& y) {
  if (y.size() != closed_link_state_size(m))
    throw ArgumentError("unpack_closed_link_state: y has size " + std::to_string(y.size()) + ", expected " +
                        std::to_string(closed_link_state_size(m)));
  return unpack<double>(m, y);
}

SE3 closed_link_frame_placement(const ClosedLinkModel& m, const ClosedLinkState& x, int frame) {
  if (frame < 0 || frame >= static_cast<int>(m.frames.size()))
    throw ArgumentError("closed_link_frame_placement: frame index " + std::to_string(frame) + " out of range");
  const ClosedLinkFrame& f = m.frames[static_cast<std::size_t>(frame)];
  if (f.link == 0) return f.placement;
  return SE3(x.R[f.link], x.r[f.link]) * f.placement;
}

// --- the seed's PD law -------------------------------------------------------------------------

ClosedLinkPDController::ClosedLinkPDController(const ClosedLinkModel& m, std::shared_ptr<const Trajectory> desired,
                                               bool velocity_feedforward)
    : m_(m), desired_(std::move(desired)), ff_(velocity_feedforward) {
  if (!desired_) throw ArgumentError("ClosedLinkPDController: no desired trajectory");
  if (desired_->size() != m.ninputs)
    throw ArgumentError("ClosedLinkPDController: the trajectory has " + std::to_string(desired_->size()) +
                        " joints, the model " + std::to_string(m.ninputs) + " inputs");
  kp.resize(m.ninputs);
  kv.resize(m.ninputs);
  ratio_.resize(m.ninputs);
  rotor_of_input_.assign(static_cast<std::size_t>(m.ninputs), -1);
  for (int j = 0; j < m.njoints(); ++j) {
    const int k = m.input[j];
    if (k < 0) continue;
    if (m.rotor[j] < 0)
      throw ModelError("ClosedLinkPDController: joint '" + m.joints[j].name +
                       "' is direct-drive; the PD law acts on rotor angles (use a callback controller)");
    kp[k] = m.joints[j].params.kp;
    kv[k] = m.joints[j].params.kv;
    ratio_[k] = m.joints[j].params.gear_ratio;
    rotor_of_input_[static_cast<std::size_t>(k)] = m.rotor[j];
  }
}

template <typename S>
void ClosedLinkPDController::law(double t, const ClosedLinkStateTpl<S>& x, VectorX<S>& u) {
  if (!(t == cached_t_)) {
    cached_ = (*desired_)(t);
    cached_t_ = t;
  }
  u.resize(m_.ninputs);
  for (int k = 0; k < m_.ninputs; ++k) {
    const int r = rotor_of_input_[static_cast<std::size_t>(k)];
    const double N = ratio_[k];
    const S rate_error = ff_ ? S(N * cached_.qd[k]) - x.theta_dot[r] : S(-x.theta_dot[r]);
    u[k] = S(kp[k]) * (S(N * cached_.q[k]) - x.theta[r]) + S(kv[k]) * rate_error;
  }
}

void ClosedLinkPDController::compute(double t, const ClosedLinkState& x, Eigen::VectorXd& u) { law<double>(t, x, u); }
void ClosedLinkPDController::compute(double t, const ClosedLinkStateTpl<Dual>& x, VectorX<Dual>& u) {
  law<Dual>(t, x, u);
}

namespace detail {
namespace {

class ClosedLinkOde : public Ode {
 public:
  ClosedLinkOde(const ClosedLinkModel& m, ClosedLinkController* c) : m_(m), ctrl_(c), d_(m), dd_(m) {
    u_ = Eigen::VectorXd::Zero(m.ninputs);
    color_columns();
  }
  int size() const override { return closed_link_state_size(m_); }
  int lower_bandwidth() const override { return size() - 1; }
  int upper_bandwidth() const override { return size() - 1; }
  bool has_projection() const override { return true; }
  void project(double, Eigen::VectorXd& y) override {
    for (int i = 0; i < m_.nlinks(); ++i) y.segment<4>(7 * i + 3).normalize();
  }

  void inputs(double t, const Eigen::VectorXd& y) {
    x_ = unpack<double>(m_, y);
    if (!ctrl_) {
      u_.setZero();
      return;
    }
    ctrl_->compute(t, x_, u_);
    if (u_.size() != m_.ninputs || !u_.allFinite())
      throw SimulationError("the controller returned " + std::to_string(u_.size()) + " inputs" +
                            (u_.allFinite() ? "" : " with non-finite entries") + " at t = " + std::to_string(t) +
                            " s (expected " + std::to_string(m_.ninputs) + " finite values)");
  }

  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& f) override {
    inputs(t, y);
    closed_link_dynamics<double>(m_, x_, u_, d_);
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
      const ClosedLinkStateTpl<Dual> x = unpack<Dual>(m_, yd);
      if (ctrl_ && ctrl_->differentiable()) ctrl_->compute(t, x, u);
      else u = u_fixed.cast<Dual>();
      closed_link_dynamics<Dual>(m_, x, u, dd_);
      state_derivative<Dual>(m_, yd, dd_, f);
      for (int row = 0; row < N; ++row) {
        const int col = sw.column_of_row[static_cast<std::size_t>(row)];
        if (col >= 0 && f[row].deriv() != 0.0) put(row, col, f[row].deriv());
      }
    }
  }
  long jacobian_nonzeros() const override { return nonzeros_; }

  const Eigen::VectorXd& u() const { return u_; }
  const ClosedLinkData& data() const { return d_; }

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
  ClosedLinkController* ctrl_;
  ClosedLinkData d_;
  ClosedLinkDataTpl<Dual> dd_;
  ClosedLinkState x_;
  Eigen::VectorXd u_;
  std::vector<Sweep> sweeps_;
  long nonzeros_ = 0;
};

class RigidLoopOde : public Ode {
 public:
  RigidLoopOde(const RigidLoopModel& m, const LoopTorqueFunction& tau, const RigidLoopSimulationOptions& o)
      : m_(m), d_(m), tau_fn_(tau), o_(o), n_(m.nv()) {
    for (int k = 0; k < n_; ++k) {
      positions.push_back(k);
      rates.push_back(n_ + k);
    }
    tau_ = Eigen::VectorXd::Zero(n_);
  }
  int size() const override { return 2 * n_; }
  int lower_bandwidth() const override { return size() - 1; }
  int upper_bandwidth() const override { return size() - 1; }
  bool has_projection() const override { return o_.project; }
  void project(double, Eigen::VectorXd& y) override {
    Eigen::VectorXd q = y.head(n_), v = y.tail(n_);
    project_to_constraints(m_, d_, q, v, o_.loop);
    y << q, v;
  }
  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& f) override {
    const Eigen::VectorXd q = y.head(n_), v = y.tail(n_);
    if (tau_fn_) {
      tau_fn_(t, q, v, tau_);
      if (tau_.size() != n_ || !tau_.allFinite())
        throw SimulationError("the torque function returned " + std::to_string(tau_.size()) +
                              " values (expected " + std::to_string(n_) + " finite ones) at t = " + std::to_string(t));
    }
    const ConstrainedDynamics cd =
        constrained_forward_dynamics(m_, d_, q, v, tau_, o_.baumgarte_alpha, o_.baumgarte_beta, o_.loop);
    f.resize(2 * n_);
    f << v, cd.a;
    if (!f.allFinite()) throw SimulationError("the rigid-loop dynamics are not finite at " + state_summary(t, y));
  }
  void band_jacobian(double t, const Eigen::VectorXd& y, const std::function<void(int, int, double)>& put) override {
    // central differences (the constrained dynamics go through eigen-decompositions)
    Eigen::VectorXd yp = y, fp, fm;
    for (int c = 0; c < size(); ++c) {
      const double h = 1e-7 * (1.0 + std::abs(y[c]));
      yp[c] = y[c] + h;
      rhs(t, yp, fp);
      yp[c] = y[c] - h;
      rhs(t, yp, fm);
      yp[c] = y[c];
      for (int r = 0; r < size(); ++r) {
        const double v = (fp[r] - fm[r]) / (2 * h);
        if (v != 0.0) put(r, c, v);
      }
    }
  }
  LoopData& data() { return d_; }

 private:
  const RigidLoopModel& m_;
  LoopData d_;
  LoopTorqueFunction tau_fn_;
  RigidLoopSimulationOptions o_;
  int n_;
  Eigen::VectorXd tau_;
};

/// The rigid loop as an index-2 stabilized DAE (Gear-Gupta-Leimkuhler) on the independent
/// constraint rows s (chosen once, at the initial configuration, by a rank-revealing QR):
///   q' = v + J_s^T mu,   rnea(q, v, v') = tau + J_s^T lambda,   J_s v = 0,   phi_s(q) = 0,
/// y = [q, v, lambda, mu]; lambda and mu are algebraic (left out of IDA's error test).
class RigidLoopDae : public Dae {
 public:
  RigidLoopDae(const RigidLoopModel& m, const LoopTorqueFunction& tau, const RigidLoopSimulationOptions& o,
               const Eigen::VectorXd& q0)
      : m_(m), d_(m), td_(m.tree), tau_fn_(tau), o_(o), n_(m.nv()) {
    const Eigen::MatrixXd& J = loop_jacobian(m, d_, q0);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J.transpose());
    qr.setThreshold(o.loop.rank_tolerance);
    for (Eigen::Index k = 0; k < qr.rank(); ++k) rows_.push_back(static_cast<int>(qr.colsPermutation().indices()[k]));
    std::sort(rows_.begin(), rows_.end());
    m_rows_ = static_cast<int>(rows_.size());
    tau_ = Eigen::VectorXd::Zero(n_);
  }
  int size() const override { return 2 * n_ + 2 * m_rows_; }

  void residual(double t, const Eigen::VectorXd& y, const Eigen::VectorXd& yp, Eigen::VectorXd& r) override {
    const Eigen::VectorXd q = y.head(n_), v = y.segment(n_, n_);
    const Eigen::VectorXd lambda = y.segment(2 * n_, m_rows_), mu = y.tail(m_rows_);
    Eigen::MatrixXd J;
    const Eigen::VectorXd phi = loop_residual(m_, d_, q, &J);
    const Eigen::MatrixXd Js = select(J);
    torques(t, q, v);
    r.resize(size());
    r.head(n_) = yp.head(n_) - v - Js.transpose() * mu;
    r.segment(n_, n_) = rnea(m_.tree, td_, q, v, Eigen::VectorXd(yp.segment(n_, n_))) - tau_ - Js.transpose() * lambda;
    r.segment(2 * n_, m_rows_) = Js * v;
    for (int k = 0; k < m_rows_; ++k) r[2 * n_ + m_rows_ + k] = phi[rows_[static_cast<std::size_t>(k)]];
  }

  /// y'(t0) = [v0, a0, 0, 0], a0 from the constrained dynamics that initial_state solved.
  Eigen::VectorXd initial_rates(double, const Eigen::VectorXd& y0) override {
    Eigen::VectorXd yp = Eigen::VectorXd::Zero(size());
    yp.head(n_) = y0.segment(n_, n_);
    yp.segment(n_, n_) = a0_;
    return yp;
  }

  /// y0 = [q0, v0, lambda0, 0] with lambda0 the multipliers of the selected rows.
  Eigen::VectorXd initial_state(double t0, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    torques(t0, q, v);
    const ConstrainedDynamics cd = constrained_forward_dynamics(m_, d_, q, v, tau_, 0, 0, o_.loop);
    a0_ = cd.a;
    // J^T lambda_full = J_s^T lambda_s: least squares on the selected rows
    const Eigen::MatrixXd J = loop_jacobian(m_, d_, q);
    const Eigen::MatrixXd Js = select(J);
    const Eigen::VectorXd f = J.transpose() * cd.lambda;
    Eigen::VectorXd y0 = Eigen::VectorXd::Zero(size());
    y0.head(n_) = q;
    y0.segment(n_, n_) = v;
    y0.segment(2 * n_, m_rows_) = Js.transpose().colPivHouseholderQr().solve(f);
    return y0;
  }

  /// The multipliers are algebraic: their tolerance only bounds the Newton iterations.
  Eigen::VectorXd absolute_tolerances(const SimulationOptions& opt) const override {
    Eigen::VectorXd a = Eigen::VectorXd::Constant(size(), opt.atol);
    if (opt.rate_atol > 0) a.segment(n_, n_).setConstant(opt.rate_atol);
    a.tail(2 * m_rows_).setConstant(1e-3);
    return a;
  }

  Eigen::VectorXd differential() const override {
    Eigen::VectorXd id = Eigen::VectorXd::Zero(size());
    id.head(2 * n_).setOnes();
    return id;
  }
  LoopData& data() { return d_; }

 private:
  Eigen::MatrixXd select(const Eigen::MatrixXd& J) const {
    Eigen::MatrixXd Js(m_rows_, J.cols());
    for (int k = 0; k < m_rows_; ++k) Js.row(k) = J.row(rows_[static_cast<std::size_t>(k)]);
    return Js;
  }
  void torques(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    if (!tau_fn_) return;
    tau_fn_(t, q, v, tau_);
    if (tau_.size() != n_ || !tau_.allFinite())
      throw SimulationError("the torque function returned " + std::to_string(tau_.size()) + " values (expected " +
                            std::to_string(n_) + " finite ones) at t = " + std::to_string(t));
  }
  const RigidLoopModel& m_;
  LoopData d_;
  Data td_;
  LoopTorqueFunction tau_fn_;
  RigidLoopSimulationOptions o_;
  int n_, m_rows_ = 0;
  std::vector<int> rows_;
  Eigen::VectorXd tau_, a0_;
};

}  // namespace
}  // namespace detail

ClosedLinkSimulationResult simulate(const ClosedLinkModel& m, const ClosedLinkState& x0, const Eigen::VectorXd& t_out,
                                    ClosedLinkController* controller, const SimulationOptions& options) {
  detail::check_request(t_out, options, "simulate (closed-link)");
  const Eigen::VectorXd y0 = pack_closed_link_state(m, x0);
  if (!y0.allFinite()) throw ArgumentError("simulate (closed-link): the initial state has non-finite entries");
  detail::ClosedLinkOde ode(m, controller);
  SimulationOptions opt = options;
  if (opt.linear_solver == SimulationOptions::LinearSolver::ReducedBand)  // the default: no 2nd-order split here
    opt.linear_solver = opt.jacobian == SimulationOptions::Jacobian::Autodiff && opt.method == SimulationOptions::Method::CvodeBdf
                            ? SimulationOptions::LinearSolver::Sparse
                            : SimulationOptions::LinearSolver::Dense;
  ClosedLinkSimulationResult res;
  const Eigen::Index K = t_out.size();
  res.t = t_out;
  res.y.resize(K, y0.size());
  res.u.resize(K, m.ninputs);
  res.joint_angle.resize(K, m.njoints());
  Eigen::VectorXd f;
  auto out = [&](int k, double t, const Eigen::VectorXd& y) {
    ode.rhs(t, y, f);
    res.y.row(k) = y.transpose();
    res.u.row(k) = ode.u().transpose();
    res.joint_angle.row(k) = ode.data().joint_angle.transpose();
  };
  std::vector<std::pair<double, int>> ev;
  detail::integrate(ode, y0, t_out, opt, out, ev, res.stats);
  return res;
}

RigidLoopSimulationResult simulate_rigid_loop(const RigidLoopModel& m, const Eigen::VectorXd& q0,
                                              const Eigen::VectorXd& v0, const Eigen::VectorXd& t_out,
                                              const LoopTorqueFunction& tau, const SimulationOptions& options,
                                              const RigidLoopSimulationOptions& loop_options) {
  detail::check_request(t_out, options, "simulate_rigid_loop");
  if (q0.size() != m.tree.nq || v0.size() != m.nv())
    throw ArgumentError("simulate_rigid_loop: q0 and v0 must have sizes " + std::to_string(m.tree.nq) + " and " +
                        std::to_string(m.nv()));
  const int n = m.nv();
  RigidLoopSimulationResult res;
  const Eigen::Index K = t_out.size();
  res.t = t_out;
  res.q.resize(K, m.tree.nq);
  res.v.resize(K, n);
  res.constraint_error.resize(K);
  LoopData ld(m);
  auto out = [&](int k, double, const Eigen::VectorXd& y) {  // y = [q, v, ...]
    res.q.row(k) = y.head(n).transpose();
    res.v.row(k) = y.segment(n, n).transpose();
    const Eigen::VectorXd phi = loop_residual(m, ld, y.head(n));
    res.constraint_error[k] = phi.size() ? phi.cwiseAbs().maxCoeff() : 0.0;
  };
  SimulationOptions opt = options;
  opt.jacobian = SimulationOptions::Jacobian::FiniteDifference;  // the solvers' own difference quotients
  if (opt.linear_solver == SimulationOptions::LinearSolver::ReducedBand) opt.linear_solver = SimulationOptions::LinearSolver::Dense;
  std::vector<std::pair<double, int>> ev;
  if (options.method == SimulationOptions::Method::IdaBdf) {
    // the DAE: the integrator enforces the constraints itself (no projection, no Baumgarte)
    Eigen::VectorXd q = q0, v = v0;
    project_to_constraints(m, ld, q, v, loop_options.loop);
    detail::RigidLoopDae dae(m, tau, loop_options, q);
    opt.linear_solver = SimulationOptions::LinearSolver::Dense;
    const auto t0 = std::chrono::steady_clock::now();
    detail::integrate_ida_dae(dae, dae.initial_state(t_out[0], q, v), t_out, opt, out, ev, res.stats);
    res.stats.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }
  detail::RigidLoopOde ode(m, tau, loop_options);
  Eigen::VectorXd y0(2 * n);
  y0 << q0, v0;
  if (loop_options.project) ode.project(t_out[0], y0);
  detail::integrate(ode, y0, t_out, opt, out, ev, res.stats);
  return res;
}

}  // namespace flexdyn
