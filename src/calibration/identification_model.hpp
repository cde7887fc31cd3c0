// The measurement model of kinematic calibration (calibration/calibrate.hpp), shared by the
// calibrator (calibrate.cpp) and pose selection (pose_selection.cpp): a sample, the parameter
// vector that is fitted, the predicted tool pose and its Jacobian (SPEC §5, seed eqs 2.6-2.10), and
// the checks of what the caller names. Internal to the library.
#pragma once
#include <string>
#include <vector>

#include "flexdyn/calibration/calibrate.hpp"

namespace flexdyn {
namespace calibration_detail {

inline const char* const kFn = "calibrate";

/// The measurement model of one sample: the tool position, and (poses) w log(R_k^T R(p)).
struct Sample {
  Eigen::VectorXd q;
  Eigen::Vector3d position;
  bool has_orientation = false;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

inline int rows_per(const Sample& s) { return s.has_orientation ? 6 : 3; }

/// What is fitted: the DH robot's parameters and (compliance-aware) the compliances c = 1/k of its
/// joints, in one vector P = [p (robot.nparams()), c_axis (nj), c_tilt (nj)]: the deflection is
/// linear in c (calibration/dh_compliance.hpp), so Gauss-Newton sees a near-linear problem.
struct Problem {
  const DhRobot& robot;
  const DhCompliance* compliance;  ///< null: rigid
  int np() const { return robot.nparams(); }
  int nc() const { return compliance ? 2 * robot.njoints() : 0; }
  int size() const { return np() + nc(); }

  Eigen::VectorXd start() const {
    Eigen::VectorXd P(size());
    P.head(np()) = robot.parameters();
    if (compliance)
      P.tail(nc()) << compliance->axial_stiffness.cwiseInverse(), compliance->tilt_stiffness.cwiseInverse();
    return P;
  }
  DhCompliance compliance_at(const Eigen::VectorXd& P) const {
    DhCompliance c = *compliance;
    const int nj = robot.njoints();
    c.axial_stiffness = P.segment(np(), nj).cwiseInverse();
    c.tilt_stiffness = P.segment(np() + nj, nj).cwiseInverse();
    return c;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out = robot.parameter_names();
    for (const char* w : {"k_axis", "k_tilt"})
      for (int j = 1; j <= nc() / 2; ++j) out.push_back(std::string(w) + "[" + std::to_string(j) + "]");
    return out;
  }
};

/// g(P) at one sample (rigid, or the linear-spring deflection; SPEC §5, seed eq 2.10) and its
/// Jacobian's columns `cols` (one forward-mode sweep each).
void evaluate(const Problem& pr, const Eigen::VectorXd& P, const Sample& s, double w, const std::vector<int>& cols,
              Eigen::Ref<Eigen::VectorXd> g, Eigen::Ref<Eigen::MatrixXd> J);

/// The exact predictions (compliance-aware: the engine's static deflection at every sample) into g.
void exact_predictions(const Problem& pr, const Eigen::VectorXd& P, const std::vector<Sample>& samples, double w,
                       Eigen::VectorXd& g);

/// The entries of P named in o.parameters (none: the default set), ArgumentError naming a bad one.
std::vector<int> selection(const Problem& pr, const CalibrationOptions& o);

/// ArgumentError unless q_samples is K x njoints and finite.
void check_samples(const DhRobot& nominal, const Eigen::MatrixXd& q_samples, Eigen::Index K);

}  // namespace calibration_detail
}  // namespace flexdyn
