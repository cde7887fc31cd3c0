// Output-following control of a robot in contact (seed 002 eqs 36-41; SPEC §3). The outputs
// y = C qs (qs: the coordinates of the robot's 1-dof joints, indexed like v) are driven along
// desired trajectories through the constrained dynamics: with the contacts of the current mode
// closed, the accelerations are affine in the actuator inputs w (generalized forces S w),
//   y_ddot = C q_ddot = A(q) w + B(q, q_dot)                      (eqs 37-39)
// and the inputs
//   w = A(q)^-1 (v - B),   v = y_d'' + K_D (y_d' - y') + K_P (y_d - y)   (eqs 40-41)
// make the output error obey e'' + K_D e' + K_P e = 0. B comes from the rigid contact dynamics
// (contact/contact_dynamics.hpp) at the actuator inputs 0, A from their response to the inputs'
// generalized forces S (contact_acceleration_response: exact, the dynamics being affine in the
// inputs; one constrained solve and its factors reused per evaluation).
//
// A walker changes what it tracks at every step: each OutputPhase names the contacts closed
// during it (the stance foot), its output map C and its desired trajectory, timed from the start
// of the phase (the impact). The hybrid simulation tells the controller of every mode change
// (Controller::contact_modes_changed). A phase may also carry a passive spring law on one
// coordinate, e.g. the ankle torque u_a = -k theta_a of eq 42: generalized force -k (s . qs) s,
// and a swing guard: a time from its start during which the other contacts cannot land.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "flexdyn/contact/contact_data.hpp"
#include "flexdyn/contact/contact_dynamics.hpp"
#include "flexdyn/contact/contact_model.hpp"
#include "flexdyn/simulation/controller.hpp"

namespace flexdyn {

struct OutputPhase {
  std::string name;
  std::vector<std::string> stance;            ///< the contacts closed in this phase (the others open)
  Eigen::MatrixXd C;                          ///< ny x nv: y = C qs, y' = C v
  std::shared_ptr<const Trajectory> desired;  ///< y_d(tau), tau = time since the phase began (size ny)
  Eigen::VectorXd spring;                     ///< nv (or empty): the sprung coordinate theta_s = spring . qs
  double spring_stiffness = 0;                ///< k: generalized force -k theta_s spring
  /// For this long after the phase begins, the other contacts cannot touch down (the swing foot
  /// scuffing mid-swing neglected, as seed 002 does; Controller::touchdown_allowed). 0: always can.
  double swing_guard = 0;
};

class OutputFollowingController : public Controller {
 public:
  /// S: nv x na, the generalized force of each actuator input (na = ny of every phase); kp, kd:
  /// the gains K_P, K_D (size ny, diagonal). ArgumentError naming the phase for sizes that do not
  /// match, a missing contact, C or spring on a coordinate that is not a 1-dof joint's, two
  /// phases with the same stance or a trajectory of the wrong size.
  OutputFollowingController(const ContactModel& m, Eigen::MatrixXd S, std::vector<OutputPhase> phases,
                            Eigen::VectorXd kp, Eigen::VectorXd kd, ContactOptions options = ContactOptions());

  void compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& u) override;
  void contact_modes_changed(double t, const std::vector<ContactMode>& modes) override;
  bool touchdown_allowed(double t, int contact) const override;
  const void* model() const override { return &m_; }
  const char* model_kind() const override { return "ContactModel"; }

  /// The phase in force (-1: none matches the closed contacts) and when it began.
  int phase() const { return phase_; }
  double phase_start() const { return t_phase_; }
  const std::vector<OutputPhase>& phases() const { return phases_; }
  /// qs: the 1-dof joints' coordinates at q (indexed like v; 0 on the other dofs).
  Eigen::VectorXd scalar_coordinates(const Eigen::VectorXd& q) const;
  /// Selects the phase of these modes directly (outside a simulation: to evaluate compute()).
  void set_modes(double t, const std::vector<ContactMode>& modes) { contact_modes_changed(t, modes); }

 private:
  const ContactModel& m_;
  Eigen::MatrixXd S_;
  std::vector<OutputPhase> phases_;
  std::vector<std::vector<int>> stance_;  ///< per phase: its contacts' indices, ascending
  Eigen::VectorXd kp_, kd_;
  ContactOptions options_;
  std::vector<int> iq_;  ///< per dof: the q index of its 1-dof joint, -1 for other dofs
  std::vector<ContactMode> modes_;
  int phase_ = -1;
  double t_phase_ = 0;
  ContactData cd_;
};

}  // namespace flexdyn
