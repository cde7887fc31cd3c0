// Output-following control through the constrained dynamics (contact/output_following.hpp).
#include "flexdyn/contact/output_following.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "../numerics/number_text.hpp"
#include "flexdyn/exception.hpp"

namespace flexdyn {

namespace {

using detail::number;

}  // namespace

OutputFollowingController::OutputFollowingController(const ContactModel& m, Eigen::MatrixXd S,
                                                     std::vector<OutputPhase> phases, Eigen::VectorXd kp,
                                                     Eigen::VectorXd kd, ContactOptions options)
    : m_(m), S_(std::move(S)), phases_(std::move(phases)), kp_(std::move(kp)), kd_(std::move(kd)),
      options_(options), coordinate_(static_cast<std::size_t>(m.nv())), cd_(m) {
  const char* fn = "OutputFollowingController";
  const int nv = m.nv();
  if (m.compliance)
    throw ArgumentError(std::string(fn) + ": the contact model has compliant joints; output following runs on the "
                        "rigid constrained dynamics (make it for a ContactModel of the rigid robot)");
  for (int i = 1; i < m.robot.njoints; ++i) {
    const auto& j = m.robot.joints[static_cast<std::size_t>(i)];
    auto& c = coordinate_[static_cast<std::size_t>(j.idx_v)];
    if (j.type == JointType::Revolute || j.type == JointType::Prismatic) c = {j.idx_q, false};
    if (j.type == JointType::RevoluteUnbounded) c = {j.idx_q, true};
    if (j.type == JointType::Planar) coordinate_[static_cast<std::size_t>(j.idx_v + 2)] = {j.idx_q + 2, true};
  }
  if (S_.rows() != nv || S_.cols() == 0 || !S_.allFinite())
    throw ArgumentError(std::string(fn) + ": S must be a finite nv x na matrix (nv = " + std::to_string(nv) + "), got " +
                        std::to_string(S_.rows()) + " x " + std::to_string(S_.cols()));
  const Eigen::Index na = S_.cols();
  if (kp_.size() != na || kd_.size() != na || !kp_.allFinite() || !kd_.allFinite())
    throw ArgumentError(std::string(fn) + ": the gains K_P and K_D need one finite entry per output (" +
                        std::to_string(na) + "), got " + std::to_string(kp_.size()) + " and " + std::to_string(kd_.size()));
  if (phases_.empty()) throw ArgumentError(std::string(fn) + ": needs at least one phase");
  auto on_scalar_dofs = [&](const Eigen::MatrixXd& X, const std::string& what) {
    for (Eigen::Index c = 0; c < X.cols(); ++c)
      if (coordinate_[static_cast<std::size_t>(c)].q < 0 && !X.col(c).isZero(0))
        throw ArgumentError(what + " acts on dof " + std::to_string(c) +
                            ", which has no joint coordinate (outputs are 1-dof joints' coordinates and planar "
                            "joints' rotation angles)");
  };
  for (std::size_t p = 0; p < phases_.size(); ++p) {
    const OutputPhase& ph = phases_[p];
    const std::string what = std::string(fn) + ": phase '" + ph.name + "'";
    std::vector<int> ids;
    for (const auto& c : ph.stance) ids.push_back(m.contact_id(c));
    std::sort(ids.begin(), ids.end());
    for (std::size_t o = 0; o < p; ++o)
      if (stance_[o] == ids)
        throw ArgumentError(what + " has the same stance contacts as phase '" + phases_[o].name + "'");
    stance_.push_back(ids);
    std::vector<int> in = ph.inputs;
    if (in.empty())
      for (int a = 0; a < na; ++a) in.push_back(a);
    for (std::size_t k = 0; k < in.size(); ++k)
      if (in[k] < 0 || in[k] >= na || (k > 0 && in[k] <= in[k - 1]))
        throw ArgumentError(what + ": inputs must be ascending column indices of S in [0, " + std::to_string(na) +
                            "), got " + std::to_string(in[k]) + " at position " + std::to_string(k));
    const Eigen::Index ny = static_cast<Eigen::Index>(in.size());
    if (ph.C.rows() != ny || ph.C.cols() != nv || !ph.C.allFinite())
      throw ArgumentError(what + ": C must be a finite " + std::to_string(ny) + " x " + std::to_string(nv) +
                          " matrix (one row per actuator input it drives), got " + std::to_string(ph.C.rows()) +
                          " x " + std::to_string(ph.C.cols()));
    on_scalar_dofs(ph.C, what + ": C");
    if (!ph.desired || ph.desired->size() != ny)
      throw ArgumentError(what + ": the desired trajectory must have " + std::to_string(ny) + " entries");
    if (ph.prescribed && ph.prescribed->size() != na - ny)
      throw ArgumentError(what + ": the prescribed inputs' trajectory must have " + std::to_string(na - ny) +
                          " entries (one per input it does not drive), got " + std::to_string(ph.prescribed->size()));
    Eigen::MatrixXd Sp(nv, ny), Sr(nv, na - ny);
    for (Eigen::Index a = 0, k = 0, r = 0; a < na; ++a) {
      if (k < ny && in[static_cast<std::size_t>(k)] == a)
        Sp.col(k++) = S_.col(a);
      else
        Sr.col(r++) = S_.col(a);
    }
    inputs_.push_back(std::move(in));
    S_phase_.push_back(std::move(Sp));
    S_rest_.push_back(std::move(Sr));
    if (ph.spring.size() != 0) {
      if (ph.spring.size() != nv || !ph.spring.allFinite())
        throw ArgumentError(what + ": spring must have nv = " + std::to_string(nv) + " finite entries");
      on_scalar_dofs(ph.spring.transpose(), what + ": spring");
    }
    if (!(ph.swing_guard >= 0) || !std::isfinite(ph.swing_guard))
      throw ArgumentError(what + ": swing_guard must be finite and >= 0, got " + number(ph.swing_guard));
    if (!(ph.spring_stiffness >= 0) || !std::isfinite(ph.spring_stiffness))
      throw ArgumentError(what + ": spring_stiffness must be finite and >= 0, got " + number(ph.spring_stiffness));
  }
  modes_.assign(static_cast<std::size_t>(m.ncontacts()), ContactMode::Open);
}

Eigen::VectorXd OutputFollowingController::scalar_coordinates(const Eigen::VectorXd& q) const {
  Eigen::VectorXd qs = Eigen::VectorXd::Zero(m_.nv());
  for (int i = 0; i < m_.nv(); ++i) {
    const Coordinate& c = coordinate_[static_cast<std::size_t>(i)];
    if (c.q >= 0) qs[i] = c.angle ? std::atan2(q[c.q + 1], q[c.q]) : q[c.q];
  }
  return qs;
}

void OutputFollowingController::contact_modes_changed(double t, const std::vector<ContactMode>& modes) {
  m_.check_modes(modes, "OutputFollowingController");
  modes_ = modes;
  std::vector<int> closed;
  for (int k = 0; k < m_.ncontacts(); ++k)
    if (modes[static_cast<std::size_t>(k)] != ContactMode::Open) closed.push_back(k);
  const int before = phase_;
  phase_ = -1;
  for (std::size_t p = 0; p < stance_.size(); ++p)
    if (stance_[p] == closed) phase_ = static_cast<int>(p);
  if (phase_ != before) t_phase_ = t;
}

bool OutputFollowingController::touchdown_allowed(double t, int contact) const {
  if (phase_ < 0) return true;
  const OutputPhase& ph = phases_[static_cast<std::size_t>(phase_)];
  const auto& st = stance_[static_cast<std::size_t>(phase_)];
  return t - t_phase_ >= ph.swing_guard || std::find(st.begin(), st.end(), contact) != st.end();
}

void OutputFollowingController::compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                        Eigen::VectorXd& u) {
  if (phase_ < 0) {
    std::string closed;
    for (int k = 0; k < m_.ncontacts(); ++k)
      if (modes_[static_cast<std::size_t>(k)] != ContactMode::Open)
        closed += (closed.empty() ? "'" : ", '") + m_.contacts[static_cast<std::size_t>(k)].name + "'";
    throw SimulationError("OutputFollowingController at t = " + number(t) + " s: no phase has the closed contacts {" +
                          closed + "}");
  }
  const auto p = static_cast<std::size_t>(phase_);
  const OutputPhase& ph = phases_[p];
  const std::vector<int>& in = inputs_[p];
  const Eigen::MatrixXd& Sp = S_phase_[p];
  const Eigen::VectorXd qs = scalar_coordinates(q);
  Eigen::VectorXd tau0 = Eigen::VectorXd::Zero(m_.nv());
  if (ph.spring.size() != 0) tau0 = -ph.spring_stiffness * ph.spring.dot(qs) * ph.spring;  // eq 42
  if (ph.prescribed) tau0 += S_rest_[p] * (*ph.prescribed)(t - t_phase_).q;
  // y'' = A w + B (eqs 37-39): the constrained accelerations at w = 0, and their response to the
  // inputs' generalized forces S (exact: the dynamics are affine in them)
  const Eigen::VectorXd B = ph.C * contact_forward_dynamics(m_, cd_, q, v, tau0, modes_, options_);
  const Eigen::Index ny = Sp.cols();
  const Eigen::MatrixXd A = ph.C * contact_acceleration_response(m_, cd_, Sp, options_);
  Eigen::VectorXd yd, yd_dot, yd_ddot;
  ph.desired->evaluate(t - t_phase_, yd, yd_dot, yd_ddot);
  const Eigen::VectorXd y = ph.C * qs, y_dot = ph.C * v;
  Eigen::VectorXd target = yd_ddot;
  for (Eigen::Index k = 0; k < ny; ++k) {
    const Eigen::Index a = in[static_cast<std::size_t>(k)];
    target[k] += kd_[a] * (yd_dot[k] - y_dot[k]) + kp_[a] * (yd[k] - y[k]);  // eq 41
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
  if (lu.rank() < ny)
    throw SimulationError("OutputFollowingController at t = " + number(t) + " s, phase '" + ph.name +
                          "': the outputs cannot be driven by the inputs here (A(q) has rank " +
                          std::to_string(lu.rank()) + " < " + std::to_string(ny) + ")");
  u = tau0 + Sp * lu.solve(target - B);  // eq 40
}

}  // namespace flexdyn
