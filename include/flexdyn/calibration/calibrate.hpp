// Kinematic calibration of a DH robot (issue 18; SPEC §5, seed 004 eqs 2.6-2.10): from joint
// angles q_k and measured tool positions (or poses) y_k, find the parameters p that minimise
//   sum_k rho(|r_k|),   r_k = y_k - pose(p, q_k)   (orientation: log(R(p, q_k)^T R_k), weighted)
// by Levenberg-Marquardt on the identification Jacobian J = d pose / d p (exact, the autodiff
// scalar), with Marquardt's column scaling and robust losses rho (Huber, Cauchy: iteratively
// reweighted). Only the identifiable part of the chosen parameters is fitted: the scaled J's
// singular vectors below rank_tolerance span combinations the data cannot see, and they are named
// (identifiability) and left at their nominal values, not silently fitted. The result has the
// identified robot, a per-iteration report (the seed's Table 3.4), residuals, the parameters'
// covariance sigma^2 (J^T W J)^+ with sigma^2 from the residuals, and the observability indices
// O1-O4 of the scaled J (Borm and Menq; Nahvi and Hollerbach):
//   O1 = (s_1 ... s_L)^(1/L) / sqrt(m),  O2 = s_L / s_1,  O3 = s_L,  O4 = s_L^2 / s_1.
// Compliance-aware calibration (options.compliance, calibration/dh_compliance.hpp): the robot's
// joints are springs loaded by gravity and the payload; the predicted pose at every sample is the
// engine's exact static deflection, the Jacobian that of the first-order deflection (autodiff), and
// the joint stiffnesses "k_axis[j]", "k_tilt[j]" can be identified with the geometry (the fit runs
// on the compliances 1/k, which the deflection is linear in; estimates and errors are reported in
// N m/rad).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "flexdyn/calibration/dh_compliance.hpp"
#include "flexdyn/calibration/dh_robot.hpp"

namespace flexdyn {

enum class RobustLoss { Squared, Huber, Cauchy };

struct CalibrationOptions {
  /// Names of the parameters to identify (DhRobot::parameter_names); none given: theta_offset, d,
  /// a and alpha of every row and the tool's position (the base given, beta kept unless named). An
  /// empty list is an ArgumentError (nothing to identify).
  /// With compliance given, also "k_axis[j]" and "k_tilt[j]" (j = 1..njoints), and none given
  /// adds every joint's two stiffnesses to the geometric default.
  std::optional<std::vector<std::string>> parameters;
  /// The joints' compliance (its stiffness values are the starting guess); none: a rigid robot.
  std::optional<DhCompliance> compliance;
  /// The predicted deflection: the engine's exact static deflection, or the linear-spring model of
  /// calibration/dh_compliance.hpp (faster; O(delta^2) from the exact one).
  enum class Deflection { Exact, Linear };
  Deflection deflection = Deflection::Exact;
  RobustLoss loss = RobustLoss::Squared;
  double loss_scale = 1e-3;          ///< m: where Huber and Cauchy start to discount a residual
  double orientation_weight = 0.1;   ///< m per rad: the weight of orientation residuals (poses)
  int max_iterations = 100;
  double tolerance = 1e-12;          ///< stop when the scaled step or the relative cost change is below it
  /// Singular values below it x the largest are unidentifiable. None: 1e-8 (rigid), 1e-5 with
  /// compliance, where the gravity moments make combinations the rigid robot cannot see (two offsets
  /// about one axis) visible by 1e-7 or less: numerically, not statistically, and Gauss-Newton
  /// steps along them are too long to converge.
  std::optional<double> rank_tolerance;
  /// Compliance-aware: also fit the geometric combinations the rigid robot cannot see (two offsets
  /// about one axis), which only the gravity moments reveal, by 1e-7 or less. Off (the default) they
  /// stay unidentifiable, named: with measurement noise their estimates are noise and Gauss-Newton
  /// creeps along them; on, noise-free data are fitted exactly.
  bool identify_rigid_null = false;
};

struct CalibrationIteration {
  int iteration = 0;
  double cost = 0;          ///< 1/2 sum of weighted squared residuals (m^2)
  double rms_position = 0;  ///< m
  double max_position = 0;  ///< m
  double lambda = 0;        ///< the Levenberg-Marquardt damping used
  Eigen::VectorXd parameters;  ///< the DH robot's (DhRobot::parameters)
  Eigen::VectorXd stiffness;   ///< compliance-aware: k_axis of every joint, then k_tilt (N m/rad)
};

struct Identifiability {
  Eigen::VectorXd singular_values;          ///< of the column-scaled identification Jacobian
  int rank = 0;
  std::vector<std::string> unidentifiable;  ///< parameters in a combination the data cannot see
  Eigen::MatrixXd null_combinations;        ///< its columns: those combinations (scaled parameters)
  Eigen::MatrixXd correlation;              ///< of the identified parameters' estimates
  double O1 = 0, O2 = 0, O3 = 0, O4 = 0;
};

struct CalibrationResult {
  DhRobot robot;                            ///< the identified robot
  std::vector<std::string> parameter_names; ///< the parameters asked for (in the covariance's order)
  std::vector<CalibrationIteration> iterations;
  Eigen::MatrixXd residuals;                ///< K x 3 (positions) or K x 6 (positions, orientations)
  Eigen::MatrixXd covariance;               ///< of the parameters asked for (stiffness in N m/rad)
  Eigen::VectorXd estimates;                ///< the parameters asked for, identified
  Eigen::VectorXd standard_errors;          ///< the square roots of the covariance's diagonal
  std::optional<DhCompliance> compliance;   ///< compliance-aware: the identified stiffness
  Identifiability identifiability;
  bool converged = false;
  std::string message;
};

/// d pose / d p at q: rows 0-2 the tool position, 3-5 (orientation) the rotation of the tool in its
/// own frame, log(R(p)^T R(p + dp)); columns the robot's nparams.
Eigen::MatrixXd identification_jacobian(const DhRobot& robot, const Eigen::VectorXd& q, bool orientation = false);
/// The same for the first-order deflected pose: columns the robot's nparams, then k_axis and
/// k_tilt of every joint (d pose / d k, per N m/rad).
Eigen::MatrixXd identification_jacobian(const DhRobot& robot, const DhCompliance& compliance, const Eigen::VectorXd& q,
                                        bool orientation = false);

/// Measured positions: q_samples K x n, positions K x 3 (m).
CalibrationResult calibrate(const DhRobot& nominal, const Eigen::MatrixXd& q_samples, const Eigen::MatrixXd& positions,
                            const CalibrationOptions& options = CalibrationOptions());
/// Measured poses (positions and orientations).
CalibrationResult calibrate(const DhRobot& nominal, const Eigen::MatrixXd& q_samples, const std::vector<SE3>& poses,
                            const CalibrationOptions& options = CalibrationOptions());

/// Pose selection: K of the N candidate joint samples (rows of `candidates`) chosen greedily to
/// maximise the observability index O1 of the column-scaled position Jacobian of the parameters
/// named (none: calibrate's default; through log det(J^T J + delta 1) while the chosen poses give
/// fewer equations than parameters). Returns the chosen rows' indices in the order chosen.
std::vector<int> select_poses(const DhRobot& nominal, const Eigen::MatrixXd& candidates, int K,
                              const std::optional<std::vector<std::string>>& parameters = std::nullopt);

}  // namespace flexdyn
