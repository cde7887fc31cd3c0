// Time integration of closed-link mechanisms (SPEC §1.5):
//   - the compliant closed-link model of seed ch. 9 (links are free bodies; orientations are
//     unit quaternions, projected back onto the unit sphere after every step, so they never
//     drift off SO(3));
//   - the rigid-loop model (tree coordinates; after every step the positions and rates are
//     projected onto phi = 0 and J v = 0 in the kinetic-energy metric; Baumgarte terms optional).
// Both use the integrators of simulation/simulate.hpp: CVODE BDF (dense or band Newton matrix;
// the compliant model's Jacobian by autodiff) and RK4; Newmark-beta needs a second-order system
// without projection (the rigid-loop model with project = false).
#pragma once
#include <functional>
#include <memory>

#include "flexdyn/closed_chain/closed_link_dynamics.hpp"
#include "flexdyn/closed_chain/loop_closure.hpp"
#include "flexdyn/simulation/simulate.hpp"

namespace flexdyn {

/// Flat state of the compliant closed-link model:
///   y = [r_i (3), quaternion_i (w, x, y, z) for links 1..L;  theta per rotor;
///        v_i (3), w_i (3, link frame) for links 1..L;        theta_dot per rotor].
Eigen::VectorXd pack_closed_link_state(const ClosedLinkModel& m, const ClosedLinkState& x);
ClosedLinkState unpack_closed_link_state(const ClosedLinkModel& m, const Eigen::VectorXd& y);
int closed_link_state_size(const ClosedLinkModel& m);

/// World placement of frame `frame` of the model (ClosedLinkModel::frames) at state x.
SE3 closed_link_frame_placement(const ClosedLinkModel& m, const ClosedLinkState& x, int frame);

/// Motor inputs of the compliant closed-link model (one per gear or direct-drive joint).
class ClosedLinkController {
 public:
  virtual ~ClosedLinkController() = default;
  virtual void compute(double t, const ClosedLinkState& x, Eigen::VectorXd& u) = 0;
  /// Differentiable controllers give the Dual version (the feedback enters CVODE's Jacobian);
  /// the others are held fixed over a Jacobian evaluation.
  virtual bool differentiable() const { return false; }
  virtual void compute(double, const ClosedLinkStateTpl<Dual>&, VectorX<Dual>&) {}
};

/// The seed's per-joint PD law on the rotors (Fig 9.6 with Table 9.4's gains):
///   u_j = k_p (N q_d - theta) - k_v theta_dot      [+ k_v N q_d_dot with velocity feed-forward]
/// (torque k_m u); q_d are joint-side angles, one per input joint (gear drive only).
class ClosedLinkPDController : public ClosedLinkController {
 public:
  ClosedLinkPDController(const ClosedLinkModel& m, std::shared_ptr<const Trajectory> desired,
                         bool velocity_feedforward = false);
  Eigen::VectorXd kp, kv;  ///< per input; from the joints' CompliantJointParams
  void compute(double t, const ClosedLinkState& x, Eigen::VectorXd& u) override;
  bool differentiable() const override { return true; }
  void compute(double t, const ClosedLinkStateTpl<Dual>& x, VectorX<Dual>& u) override;

 private:
  template <typename S>
  void law(double t, const ClosedLinkStateTpl<S>& x, VectorX<S>& u);
  const ClosedLinkModel& m_;
  std::shared_ptr<const Trajectory> desired_;
  bool ff_;
  Eigen::VectorXd ratio_;
  std::vector<int> rotor_of_input_;
  double cached_t_ = std::numeric_limits<double>::quiet_NaN();
  TrajectoryPoint cached_;
};

class ClosedLinkCallbackController : public ClosedLinkController {
 public:
  using Function = std::function<void(double, const ClosedLinkState&, Eigen::VectorXd&)>;
  explicit ClosedLinkCallbackController(Function f) : f_(std::move(f)) {}
  void compute(double t, const ClosedLinkState& x, Eigen::VectorXd& u) override { f_(t, x, u); }

 private:
  Function f_;
};

struct ClosedLinkSimulationResult {
  Eigen::VectorXd t;
  Eigen::MatrixXd y;  ///< one packed state per output time (pack_closed_link_state)
  Eigen::MatrixXd u;  ///< motor inputs per output time
  Eigen::MatrixXd joint_angle;  ///< per output time and joint: theta / N or the passive twist
  SimulationStats stats;
};

/// Forward dynamics of the compliant closed-link model under `controller` (nullptr: u = 0).
ClosedLinkSimulationResult simulate(const ClosedLinkModel& m, const ClosedLinkState& x0, const Eigen::VectorXd& t_out,
                                    ClosedLinkController* controller,
                                    const SimulationOptions& options = SimulationOptions());

struct RigidLoopSimulationOptions {
  bool project = true;            ///< project q and v onto the constraints after every step
  double baumgarte_alpha = 0;     ///< J a = -J_dot v - 2 alpha J v - beta^2 phi
  double baumgarte_beta = 0;
  LoopOptions loop;
};

struct RigidLoopSimulationResult {
  Eigen::VectorXd t;
  Eigen::MatrixXd q, v;  ///< one row per output time
  Eigen::VectorXd constraint_error;  ///< max |phi| per output time
  SimulationStats stats;
};

/// Generalized forces on the tree coordinates: tau(t, q, v).
using LoopTorqueFunction = std::function<void(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd&)>;

/// Forward dynamics of the rigid closed mechanism from an assembled (q0, v0).
RigidLoopSimulationResult simulate_rigid_loop(const RigidLoopModel& m, const Eigen::VectorXd& q0,
                                              const Eigen::VectorXd& v0, const Eigen::VectorXd& t_out,
                                              const LoopTorqueFunction& tau = nullptr,
                                              const SimulationOptions& options = SimulationOptions(),
                                              const RigidLoopSimulationOptions& loop_options = RigidLoopSimulationOptions());

}  // namespace flexdyn
