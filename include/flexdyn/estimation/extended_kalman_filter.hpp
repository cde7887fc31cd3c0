// A continuous-discrete extended Kalman filter (issue 17; seed 001 ch. 4): the state follows
//   x' = f(x, u) + w,   w ~ white noise of intensity Q          (between measurements)
// and is measured at discrete times as
//   y_k = H x_k + v_k,  v_k ~ N(0, R).
// predict(dt, u) carries the mean and the covariance over dt with u held,
//   x' = f(x, u),   P' = F P + P F^T + Q,   F = df/dx (exact, the autodiff scalar),
// in substeps (h rho(F) <= 1 at the start unless given): the mean by classical RK4, the covariance
// by the substep's exact transition with F frozen at its start (Van Loan's block exponential:
// P <- Phi P Phi^T + Q_d, exact for a linear f, positive on stiff models with the automatic
// substeps; given substeps with h rho(F) >> 1 make exp(-F h) overflow); update(y) applies
// the measurement with the Joseph form P = (I - K H) P (I - K H)^T + K R K^T, which keeps P
// symmetric and positive. Any model whose rates can be written on the autodiff scalar: the
// factories give the drivetrain (its state without the energy accounts), the rigid robot
// (y = (q, v), u = tau), the small-deformation model (y = (x, xd), u the motor inputs) and the
// exact compliant model in its embedding coordinates (y = (q, v), size nq + nv, unit quaternions
// and the covariance's tangent space projected back after every substep and update: set_projection).
// Bad input (sizes, non-finite entries, a Q or R that is not symmetric positive (semi)definite, a
// NaN measurement) is an ArgumentError naming the argument; a covariance that stops being finite
// is a SimulationError naming the time.
#pragma once
#include <functional>

#include <Eigen/Dense>

#include "flexdyn/compliant/model.hpp"
#include "flexdyn/drivetrain/model.hpp"
#include "flexdyn/model/model.hpp"
#include "flexdyn/scalar/dual.hpp"
#include "flexdyn/small_deformation/model.hpp"
#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

class ExtendedKalmanFilter {
 public:
  /// f(x, u) on the autodiff scalar (the filter seeds the derivatives).
  using Rates = std::function<VectorX<Dual>(const VectorX<Dual>& x, const VectorX<Dual>& u)>;

  /// nx states and nu inputs; H (ny x nx), Q (nx x nx, symmetric >= 0), R (ny x ny, symmetric > 0),
  /// the initial estimate x0 and its covariance P0 (symmetric >= 0).
  ExtendedKalmanFilter(int nx, int nu, Rates f, const Eigen::MatrixXd& H, const Eigen::MatrixXd& Q,
                       const Eigen::MatrixXd& R, const Eigen::VectorXd& x0, const Eigen::MatrixXd& P0);

  /// The drivetrain's state without its energy accounts (size nx - 5), u its inputs; static
  /// friction regularised with friction_epsilon > 0, else on its sliding law with sgn w.
  static ExtendedKalmanFilter drivetrain(const DrivetrainModel& m, const Eigen::MatrixXd& H, const Eigen::MatrixXd& Q,
                                         const Eigen::MatrixXd& R, const Eigen::VectorXd& x0,
                                         const Eigen::MatrixXd& P0, double friction_epsilon = 0);
  /// The rigid robot, y = (q, v), u = tau (revolute and prismatic joints only).
  static ExtendedKalmanFilter rigid(const Model& model, const Eigen::MatrixXd& H, const Eigen::MatrixXd& Q,
                                    const Eigen::MatrixXd& R, const Eigen::VectorXd& x0, const Eigen::MatrixXd& P0);
  /// The small-deformation model, y = (x, xd), u the motor inputs.
  static ExtendedKalmanFilter small_deformation(const SmallDeformationModel& sm, const Eigen::MatrixXd& H,
                                                const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                                const Eigen::VectorXd& x0, const Eigen::MatrixXd& P0);

  /// The exact compliant model (compliant/model.hpp) in its embedding coordinates: y = (q, v), size
  /// nq + nv (the links' free flyers carry unit quaternions; x0's must be unit), u the motor inputs;
  /// f = (configuration_rate(q, v), compliant_forward_dynamics of q with its quaternions
  /// normalised), friction included. Q, P0 and H are in the same coordinates. After every substep
  /// and update the mean's quaternions are normalised and P loses their radial directions (P <- Pi P
  /// Pi^T, Pi = 1 - n n^T on each unit quaternion n), which nothing observes.
  static ExtendedKalmanFilter compliant(const CompliantModel& cm, const Eigen::MatrixXd& H, const Eigen::MatrixXd& Q,
                                        const Eigen::MatrixXd& R, const Eigen::VectorXd& x0,
                                        const Eigen::MatrixXd& P0);

  /// Applied to the mean and the covariance after every predict substep and every update: a
  /// projection back onto the state's manifold and its tangent space (the compliant factory
  /// normalises the quaternions and removes their radial direction from P); empty: none.
  using Projection = std::function<void(Eigen::VectorXd& x, Eigen::MatrixXd& P)>;
  void set_projection(Projection p) { project_ = std::move(p); }

  /// Mean and covariance over dt > 0 with u held; substeps 0: ceil(dt rho(F)) at the start, at least 1.
  void predict(double dt, const Eigen::VectorXd& u, int substeps = 0);
  /// The measurement y (size ny): the innovation, its covariance, the gain, the corrected estimate.
  void update(const Eigen::VectorXd& y);
  /// predict then update.
  void step(double dt, const Eigen::VectorXd& u, const Eigen::VectorXd& y, int substeps = 0) {
    predict(dt, u, substeps);
    update(y);
  }

  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }
  const Eigen::VectorXd& innovation() const { return innovation_; }        ///< y - H x (before the update)
  const Eigen::MatrixXd& innovation_covariance() const { return S_; }      ///< H P H^T + R
  const Eigen::MatrixXd& gain() const { return K_; }
  double time() const { return t_; }                                       ///< the sum of the predicted dt
  int nx() const { return nx_; }
  int nu() const { return nu_; }
  int ny() const { return static_cast<int>(H_.rows()); }
  /// f(x, u) and F = df/dx at (x, u): one forward-mode sweep per state entry.
  void rates(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& f, Eigen::MatrixXd& F) const;
  void set_state(const Eigen::VectorXd& x, const Eigen::MatrixXd& P);

 private:
  int nx_, nu_;
  Rates f_;
  Projection project_;
  Eigen::MatrixXd H_, Q_, R_;
  Eigen::VectorXd x_, innovation_;
  Eigen::MatrixXd P_, S_, K_;
  double t_ = 0;
};

}  // namespace flexdyn
