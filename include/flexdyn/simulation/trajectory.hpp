// Joint trajectories for the controllers and the prescribed-motion (inverse
// dynamics) simulations (SPEC §1.3-1.4, seed Figs 7.7-7.11 and 8.4):
// point-to-point profiles from q0 to q1 over [t0, t0 + T] whose acceleration has
// a given shape, and cubic splines through sampled points.
//   second_degree  the seed's 2nd-degree acceleration curve: a parabola up over
//                  the first half (zero at both ends, peak 6 dq / T^2), mirrored down
//   bang_bang      +4 dq / T^2 over the first half, -4 dq / T^2 over the second
//   triangular     a triangle up (peak 8 dq / T^2 at T/4), mirrored down
// Before t0 the trajectory rests at q0, after t0 + T at q1.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

struct TrajectoryPoint {
  Eigen::VectorXd q, qd, qdd;
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual int size() const = 0;
  /// Position, velocity and acceleration at time t.
  virtual void evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const = 0;
  TrajectoryPoint operator()(double t) const {
    TrajectoryPoint p;
    evaluate(t, p.q, p.qd, p.qdd);
    return p;
  }
};

enum class AccelerationProfile { SecondDegree, BangBang, Triangular };

/// Parses "second_degree", "bang_bang", "triangular" (ArgumentError otherwise).
AccelerationProfile acceleration_profile_from_string(const std::string& name);

class PointToPointTrajectory : public Trajectory {
 public:
  PointToPointTrajectory(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double duration,
                         AccelerationProfile profile, double t0 = 0.0);
  int size() const override { return static_cast<int>(q0_.size()); }
  void evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const override;
  /// The normalised profile s(tau), s'(tau), s''(tau) on tau in [0, 1] (s(0) = 0, s(1) = 1).
  static void shape(AccelerationProfile p, double tau, double& s, double& ds, double& dds);

 private:
  Eigen::VectorXd q0_, q1_;
  double T_, t0_;
  AccelerationProfile profile_;
};

/// Natural cubic spline through (t_k, q_k) per joint (knots strictly increasing, at least 2);
/// constant outside [t_first, t_last].
class SplineTrajectory : public Trajectory {
 public:
  SplineTrajectory(const Eigen::VectorXd& times, const Eigen::MatrixXd& points);  // points: K x n
  int size() const override { return static_cast<int>(q_.cols()); }
  void evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const override;

 private:
  Eigen::VectorXd t_;
  Eigen::MatrixXd q_, m_;  ///< knot values and second derivatives (K x n)
};

/// Trajectories side by side (each of any size, each with its own timing): the entries of the
/// first, then those of the second, ... (seed 002's leg lengths and hip angle, each with its own
/// settling time). ArgumentError for an empty list or a null part.
class StackedTrajectory : public Trajectory {
 public:
  explicit StackedTrajectory(std::vector<std::shared_ptr<const Trajectory>> parts);
  int size() const override { return n_; }
  void evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const override;

 private:
  std::vector<std::shared_ptr<const Trajectory>> parts_;
  int n_ = 0;
};

}  // namespace flexdyn
