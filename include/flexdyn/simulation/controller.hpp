// Motor controllers for simulations of the small-deformation arm (SPEC §1.4,
// seed Fig 8.4). A controller maps (t, x, xd) to the motor inputs u (size n:
// rotor torque for gear drive, axial torque for direct drive).
//   PDController           u = k_m (k_p s (q_d - q) - k_v s q_dot) [+ gravity feed-forward]
//                          (with velocity feed-forward: k_v s (q_dot_d - q_dot) instead of -k_v s q_dot)
//                          with s = N for gear drive (the seed's motor-side angles: the bracket is
//                          dimensionless with k_p in 1/rad, k_v in s/rad) and s = 1 for direct drive
//   ComputedTorqueController  u = (M(q) (q_dd_d + K_v (q_dot_d - q_dot) + K_p (q_d - q)) + h(q, q_dot)) / s
//                          on the rigid model (rotor inertia N^2 Ia added to M's diagonal)
//   CallbackController     any std::function (Python callables in the bindings)
// Controllers that are differentiable supply a Dual version, so the integrator's
// autodiff Jacobian includes the feedback; others are held fixed in the Jacobian.
#pragma once
#include <functional>
#include <limits>
#include <memory>

#include "flexdyn/model/data.hpp"
#include "flexdyn/small_deformation/model.hpp"
#include "flexdyn/scalar/dual.hpp"
#include "flexdyn/simulation/trajectory.hpp"

namespace flexdyn {

class Controller {
 public:
  virtual ~Controller() = default;
  virtual void compute(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& xd, Eigen::VectorXd& u) = 0;
  virtual bool differentiable() const { return false; }
  virtual void compute(double t, const VectorX<Dual>& x, const VectorX<Dual>& xd, VectorX<Dual>& u);
};

class PDController : public Controller {
 public:
  /// Gains from the model's joints (kp, kv, motor_constant of CompliantJointParams); the gravity
  /// feed-forward adds the rigid model's gravity torques at q_d (divided by s).
  PDController(const SmallDeformationModel& sm, std::shared_ptr<const Trajectory> desired,
               bool gravity_compensation = false, bool velocity_feedforward = false);
  Eigen::VectorXd kp, kv, km, scale;  ///< per joint; may be changed after construction
  void compute(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& xd, Eigen::VectorXd& u) override;
  bool differentiable() const override { return true; }
  void compute(double t, const VectorX<Dual>& x, const VectorX<Dual>& xd, VectorX<Dual>& u) override;

 private:
  template <typename S>
  void law(double t, const VectorX<S>& x, const VectorX<S>& xd, VectorX<S>& u);
  const SmallDeformationModel& sm_;
  std::shared_ptr<const Trajectory> desired_;
  bool gravity_, velocity_ff_;
  Data rigid_data_;
  // the desired point and its gravity torques at the last time asked (Newton iterations and
  // Jacobian sweeps evaluate the controller many times at one t)
  double cached_t_ = std::numeric_limits<double>::quiet_NaN();
  TrajectoryPoint cached_;
  Eigen::VectorXd cached_gravity_;
};

class ComputedTorqueController : public Controller {
 public:
  ComputedTorqueController(const SmallDeformationModel& sm, std::shared_ptr<const Trajectory> desired, double kp,
                           double kv);
  void compute(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& xd, Eigen::VectorXd& u) override;

 private:
  const SmallDeformationModel& sm_;
  std::shared_ptr<const Trajectory> desired_;
  double kp_, kv_;
  Data data_;
  Eigen::VectorXd rotor_;  ///< N^2 Ia per joint (gear drive), added to M's diagonal
};

class CallbackController : public Controller {
 public:
  using Function = std::function<void(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd&)>;
  explicit CallbackController(Function f) : f_(std::move(f)) {}
  void compute(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& xd, Eigen::VectorXd& u) override {
    f_(t, x, xd, u);
  }

 private:
  Function f_;
};

/// Motor-side joint angles and rates (q_i, q_i_dot) of a small-deformation state.
Eigen::VectorXd motor_angles(const SmallDeformationModel& sm, const Eigen::VectorXd& x);

}  // namespace flexdyn
