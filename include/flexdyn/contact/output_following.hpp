// Output-following control of a robot in contact (seed 002 eqs 36-41; SPEC §3). The outputs
// y = C qs (qs: the joint coordinates, indexed like v: the 1-dof joints' and, of a planar joint,
// its rotation angle; angles stored as (cos, sin) read atan2(sin, cos), in (-pi, pi]) are driven along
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
// and a swing guard: a time from its start during which the other contacts cannot land. A phase
// may drive only some of the actuator inputs (OutputPhase::inputs) and prescribe the others as
// functions of time (OutputPhase::prescribed; 0 without): a sole's equivalent friction moment,
// say, acts only while the foot is on the wall (seed 003 §3.2.3, u = [F, tau, M_f]).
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
  /// The actuator inputs (columns of S) this phase drives, ascending; the others are 0 in it.
  /// Empty: all of them. Output i is driven through input inputs[i] and takes its gains.
  std::vector<int> inputs;
  /// The values of the inputs it does not drive, ascending, by the time since the phase began
  /// (size na - ny; null: 0). Known, so the outputs still follow exactly (they enter B).
  std::shared_ptr<const Trajectory> prescribed;
};

class OutputFollowingController : public Controller {
 public:
  /// S: nv x na, the generalized force of each actuator input (ny of a phase = the number of
  /// inputs it drives, na unless it names them); kp, kd: the gains K_P, K_D of each input's
  /// output (size na, diagonal). ArgumentError naming the phase for sizes that do not match, a
  /// missing contact, inputs out of range or not ascending, C or spring on a coordinate that is
  /// not a joint coordinate (above), two phases with the same stance or a trajectory of the wrong
  /// size.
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
  /// qs: the joint coordinates at q (indexed like v; 0 on the dofs that have none: a planar
  /// joint's translations, a free flyer's).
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
  struct Coordinate {
    int q = -1;          ///< its index in q (-1: this dof has no coordinate)
    bool angle = false;  ///< stored as (cos, sin) at q, q + 1
  };
  std::vector<Coordinate> coordinate_;     ///< per dof
  std::vector<std::vector<int>> inputs_;   ///< per phase: the inputs it drives
  std::vector<Eigen::MatrixXd> S_phase_;   ///< per phase: those columns of S
  std::vector<Eigen::MatrixXd> S_rest_;    ///< per phase: the other columns (the prescribed inputs)
  std::vector<ContactMode> modes_;
  int phase_ = -1;
  double t_phase_ = 0;
  ContactData cd_;
};

}  // namespace flexdyn
