// Motor controllers for every model (SPEC §1.4, seed Figs 8.4 and 9.6). A controller maps the
// time and the model's own state (q, v) to the motor inputs u (size model.nu()):
//   CompliantModel         q, v: the augmented configuration and velocity; u per rigid dof
//                          (rotor torque for gear drive, axial torque for direct drive, joint torque
//                          for rigid joints; free-flyer entries unused)
//   SmallDeformationModel  q, v: the state x, xd; u per joint (as above)
//   ClosedLinkModel        q, v: closed_chain/closed_link_data.hpp; u per input joint, a command
//                          (the dynamics apply the torque k_m u, seed 9.25)
//   RigidLoopModel         q, v: the tree coordinates; u: generalized forces on them (size nv)
//   ContactModel           q, v: the robot's (with compliant joints: the augmented tree's); u as
//                          the robot's (generalized forces, or the CompliantModel's motor inputs)
// The motors of a model (MotorMap) say where each motor-side joint angle lives in (q, v): the
// rotor angle over N (gear drive), the joint coordinate (rigid joints, rigid loops), the free
// twist of the link (direct drive in the exact model), so one control law serves every model:
//   PDController              u = k_m (k_p s (q_d - q_m) - k_v s q_m_dot) [+ gravity feed-forward]
//                             (velocity feed-forward: k_v s (q_d_dot - q_m_dot)); s = N for gear
//                             drive, 1 otherwise; k_p (1/rad), k_v (s/rad), k_m from each joint's
//                             CompliantJointParams, adjustable after construction
//   ComputedTorqueController  u = (M(q_m) (q_d_dd + K_v (q_d_dot - q_m_dot) + K_p (q_d - q_m)) + h) / s
//                             on the rigid robot, rotor inertia N^2 Ia added (fixed-base tree models)
//   CallbackController        any std::function (Python callables in the bindings)
// The desired trajectory has one entry per motor (MotorMap::motors, in joint order). Controllers
// that are differentiable supply a Dual version, so the integrator's autodiff Jacobian includes
// the feedback; the others are held fixed over a Jacobian evaluation.
#pragma once
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "flexdyn/closed_chain/closed_link_model.hpp"
#include "flexdyn/closed_chain/rigid_loop_model.hpp"
#include "flexdyn/compliant/model.hpp"
#include "flexdyn/contact/contact.hpp"
#include "flexdyn/model/data.hpp"
#include "flexdyn/scalar/dual.hpp"
#include "flexdyn/simulation/trajectory.hpp"
#include "flexdyn/small_deformation/model.hpp"

namespace flexdyn {

class ContactModel;

/// Where one motor reads its motor-side joint angle and rate in a model's state (q, v).
struct MotorCoordinate {
  enum class Kind {
    Scaled,  ///< q_m = scale q[iq], q_m_dot = scale v[iv]
    CosSin,  ///< q_m = atan2(q[iq + 1], q[iq]) (unbounded revolute), q_m_dot = v[iv]
    Twist    ///< the free twist about `axis` of the free-flyer pose at q[iq..iq+7) (compliant/joint_twist.hpp)
  };
  Kind kind = Kind::Scaled;
  int iq = 0, iv = 0;
  double scale = 1;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  int input = 0;             ///< the entry of u it drives
  std::string joint;         ///< the joint's name
  double ratio = 1;          ///< s: the gear ratio for gear drive, 1 otherwise
  double kp = 0, kv = 0, km = 1;  ///< the joint's PD gains and motor constant
  double reflected_inertia = 0;   ///< N^2 Ia of its rotor (computed torque)
  int rigid_joint = -1;      ///< its joint in the rigid robot (MotorMap::rigid), -1: none
};

/// The motors of a model.
struct MotorMap {
  int nu = 0;                             ///< size of u
  std::vector<MotorCoordinate> motors;    ///< the desired trajectory's order
  const Model* rigid = nullptr;           ///< the rigid robot (tree models): gravity, computed torque
  const void* model = nullptr;            ///< the model it was made for
  std::string model_kind;                 ///< "CompliantModel", "SmallDeformationModel", ...
  int size() const { return static_cast<int>(motors.size()); }
};

MotorMap motor_map(const CompliantModel& cm);
MotorMap motor_map(const SmallDeformationModel& sm);
MotorMap motor_map(const ClosedLinkModel& m);
MotorMap motor_map(const RigidLoopModel& m);
/// Every 1-dof joint of the robot (u: its generalized force, gains 0 until set), or with compliant
/// joints the CompliantModel's motors.
MotorMap motor_map(const ContactModel& m);

/// Motor-side angles and rates (size map.size()) at the state (q, v); any scalar.
template <typename S>
void motor_angles(const MotorMap& map, const VectorX<S>& q, const VectorX<S>& v, VectorX<S>& qm, VectorX<S>& qm_dot);

/// The rigid robot's configuration at motor-side angles qm (continuous joints: cos, sin); the
/// robot must have no free-flyer (ArgumentError naming fn otherwise).
Eigen::VectorXd rigid_configuration(const MotorMap& map, const Eigen::VectorXd& qm, const char* fn);

class Controller {
 public:
  virtual ~Controller() = default;
  /// u (resized to the model's nu) at time t and state (q, v).
  virtual void compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& u) = 0;
  virtual bool differentiable() const { return false; }
  virtual void compute(double t, const VectorX<Dual>& q, const VectorX<Dual>& v, VectorX<Dual>& u);
  /// The model this controller was made for (its address and kind, "CompliantModel", ...), or
  /// nullptr (any model). Both are compared: a SmallDeformationModel and the CompliantModel it holds
  /// as its first member share an address.
  virtual const void* model() const { return nullptr; }
  virtual const char* model_kind() const { return ""; }
  /// Hybrid simulations (ContactModel) call this at the start and after every change of the
  /// contact modes, with the modes (one per contact) that hold from time t on, before the inputs
  /// of the new mode are computed (contact/output_following.hpp: step-relative trajectories).
  virtual void contact_modes_changed(double /*t*/, const std::vector<ContactMode>& /*modes*/) {}
  /// Whether the open contact k may touch down at t; while false, its point passes through its
  /// plane unseen (a walker's swing foot scuffing the ground mid-swing, neglected as seed 002 does).
  /// Should it lie behind the plane when allowed again, it lands at once.
  virtual bool touchdown_allowed(double /*t*/, int /*contact*/) const { return true; }
};

class PDController : public Controller {
 public:
  PDController(const CompliantModel& cm, std::shared_ptr<const Trajectory> desired, bool gravity_compensation = false,
               bool velocity_feedforward = false);
  PDController(const SmallDeformationModel& sm, std::shared_ptr<const Trajectory> desired,
               bool gravity_compensation = false, bool velocity_feedforward = false);
  PDController(const ClosedLinkModel& m, std::shared_ptr<const Trajectory> desired, bool gravity_compensation = false,
               bool velocity_feedforward = false);
  PDController(const RigidLoopModel& m, std::shared_ptr<const Trajectory> desired, bool gravity_compensation = false,
               bool velocity_feedforward = false);
  PDController(const ContactModel& m, std::shared_ptr<const Trajectory> desired, bool gravity_compensation = false,
               bool velocity_feedforward = false);
  Eigen::VectorXd kp, kv, km, scale;  ///< per motor; may be changed after construction
  void compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& u) override;
  bool differentiable() const override { return true; }
  void compute(double t, const VectorX<Dual>& q, const VectorX<Dual>& v, VectorX<Dual>& u) override;
  const void* model() const override { return map_.model; }
  const char* model_kind() const override { return map_.model_kind.c_str(); }
  const MotorMap& motors() const { return map_; }

 private:
  PDController(MotorMap map, std::shared_ptr<const Trajectory> desired, bool gravity, bool velocity_ff);
  template <typename S>
  void law(double t, const VectorX<S>& q, const VectorX<S>& v, VectorX<S>& u);
  MotorMap map_;
  std::shared_ptr<const Trajectory> desired_;
  bool gravity_, velocity_ff_;
  std::unique_ptr<Data> rigid_data_;
  // the desired point and its gravity torques at the last time asked (Newton iterations and
  // Jacobian sweeps evaluate the controller many times at one t)
  double cached_t_ = std::numeric_limits<double>::quiet_NaN();
  TrajectoryPoint cached_;
  Eigen::VectorXd cached_gravity_;
  Eigen::VectorXd qm_, qm_dot_;  // scratch of the double law
};

class ComputedTorqueController : public Controller {
 public:
  ComputedTorqueController(const CompliantModel& cm, std::shared_ptr<const Trajectory> desired, double kp, double kv);
  ComputedTorqueController(const SmallDeformationModel& sm, std::shared_ptr<const Trajectory> desired, double kp,
                           double kv);
  void compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& u) override;
  const void* model() const override { return map_.model; }
  const char* model_kind() const override { return map_.model_kind.c_str(); }

 private:
  ComputedTorqueController(MotorMap map, std::shared_ptr<const Trajectory> desired, double kp, double kv);
  MotorMap map_;
  std::shared_ptr<const Trajectory> desired_;
  double kp_, kv_;
  Data data_;
};

class CallbackController : public Controller {
 public:
  using Function = std::function<void(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd&)>;
  explicit CallbackController(Function f) : f_(std::move(f)) {}
  void compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& u) override {
    f_(t, q, v, u);
  }

 private:
  Function f_;
};

}  // namespace flexdyn
