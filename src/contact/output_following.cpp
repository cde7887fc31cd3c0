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

bool scalar_joint(JointType t) { return t == JointType::Revolute || t == JointType::Prismatic; }

}  // namespace

OutputFollowingController::OutputFollowingController(const ContactModel& m, Eigen::MatrixXd S,
                                                     std::vector<OutputPhase> phases, Eigen::VectorXd kp,
                                                     Eigen::VectorXd kd, ContactOptions options)
    : m_(m), S_(std::move(S)), phases_(std::move(phases)), kp_(std::move(kp)), kd_(std::move(kd)),
      options_(options), iq_(static_cast<std::size_t>(m.nv()), -1), cd_(m) {
  const char* fn = "OutputFollowingController";
  const int nv = m.nv();
  if (m.compliance)
    throw ArgumentError(std::string(fn) + ": the contact model has compliant joints; output following runs on the "
                        "rigid constrained dynamics (make it for a ContactModel of the rigid robot)");
  for (int i = 1; i < m.robot.njoints; ++i) {
    const auto& j = m.robot.joints[static_cast<std::size_t>(i)];
    if (scalar_joint(j.type)) iq_[static_cast<std::size_t>(j.idx_v)] = j.idx_q;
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
      if (iq_[static_cast<std::size_t>(c)] < 0 && !X.col(c).isZero(0))
        throw ArgumentError(what + " acts on dof " + std::to_string(c) +
                            ", which is not a revolute or prismatic joint's (outputs are 1-dof joint coordinates)");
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
    if (ph.C.rows() != na || ph.C.cols() != nv || !ph.C.allFinite())
      throw ArgumentError(what + ": C must be a finite " + std::to_string(na) + " x " + std::to_string(nv) +
                          " matrix (one row per actuator input), got " + std::to_string(ph.C.rows()) + " x " +
                          std::to_string(ph.C.cols()));
    on_scalar_dofs(ph.C, what + ": C");
    if (!ph.desired || ph.desired->size() != na)
      throw ArgumentError(what + ": the desired trajectory must have " + std::to_string(na) + " entries");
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
  for (int i = 0; i < m_.nv(); ++i)
    if (iq_[static_cast<std::size_t>(i)] >= 0) qs[i] = q[iq_[static_cast<std::size_t>(i)]];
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
  const OutputPhase& ph = phases_[static_cast<std::size_t>(phase_)];
  const Eigen::VectorXd qs = scalar_coordinates(q);
  Eigen::VectorXd tau0 = Eigen::VectorXd::Zero(m_.nv());
  if (ph.spring.size() != 0) tau0 = -ph.spring_stiffness * ph.spring.dot(qs) * ph.spring;  // eq 42
  // y'' = A w + B (eqs 37-39): the constrained accelerations at w = 0, and their response to the
  // inputs' generalized forces S (exact: the dynamics are affine in them)
  const Eigen::VectorXd B = ph.C * contact_forward_dynamics(m_, cd_, q, v, tau0, modes_, options_);
  const Eigen::Index na = S_.cols();
  const Eigen::MatrixXd A = ph.C * contact_acceleration_response(m_, cd_, S_, options_);
  Eigen::VectorXd yd, yd_dot, yd_ddot;
  ph.desired->evaluate(t - t_phase_, yd, yd_dot, yd_ddot);
  const Eigen::VectorXd y = ph.C * qs, y_dot = ph.C * v;
  const Eigen::VectorXd target =
      yd_ddot + kd_.cwiseProduct(yd_dot - y_dot) + kp_.cwiseProduct(yd - y);  // eq 41
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
  if (lu.rank() < na)
    throw SimulationError("OutputFollowingController at t = " + number(t) + " s, phase '" + ph.name +
                          "': the outputs cannot be driven by the inputs here (A(q) has rank " +
                          std::to_string(lu.rank()) + " < " + std::to_string(na) + ")");
  u = tau0 + S_ * lu.solve(target - B);  // eq 40
}

}  // namespace flexdyn
