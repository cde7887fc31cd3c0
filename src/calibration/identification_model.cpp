// The measurement model of kinematic calibration (identification_model.hpp) and the
// identification Jacobian (calibration/calibrate.hpp).
#include "identification_model.hpp"

#include <algorithm>

#include "flexdyn/exception.hpp"
#include "flexdyn/scalar/dual.hpp"

namespace flexdyn {
namespace calibration_detail {

void evaluate(const Problem& pr, const Eigen::VectorXd& P, const Sample& s, double w, const std::vector<int>& cols,
              Eigen::Ref<Eigen::VectorXd> g, Eigen::Ref<Eigen::MatrixXd> J) {
  const int m = rows_per(s), np = pr.np();
  VectorX<Dual> pd(np), cd(pr.nc()), qd(s.q.size());
  for (Eigen::Index k = 0; k < s.q.size(); ++k) qd[k] = Dual(s.q[k], 0.0);
  const int sweeps = std::max<int>(1, static_cast<int>(cols.size()));
  for (int c = 0; c < sweeps; ++c) {
    const int seed = cols.empty() ? -1 : cols[static_cast<std::size_t>(c)];
    for (int k = 0; k < np; ++k) pd[k] = Dual(P[k], k == seed ? 1.0 : 0.0);
    for (int k = 0; k < pr.nc(); ++k) {
      cd[k] = Dual(P[np + k], np + k == seed ? 1.0 : 0.0);
    }
    const SE3Tpl<Dual> T = pr.compliance ? dh_deflected_pose<Dual>(pr.robot, *pr.compliance, pd, cd, qd)
                                         : dh_pose<Dual>(pr.robot, pd, qd);
    Eigen::Matrix<Dual, 6, 1> out;
    out.head<3>() = T.p;
    if (s.has_orientation) out.tail<3>() = Dual(w) * so3_log<Dual>(Matrix3<Dual>(s.R.cast<Dual>().transpose() * T.R));
    for (int row = 0; row < m; ++row) {
      if (c == 0) g[row] = out[row].value();
      if (!cols.empty()) J(row, c) = out[row].deriv();
    }
  }
}

void exact_predictions(const Problem& pr, const Eigen::VectorXd& P, const std::vector<Sample>& samples, double w,
                       Eigen::VectorXd& g) {
  const CompliantModel model = to_compliant_model(pr.robot.with_parameters(P.head(pr.np())), pr.compliance_at(P));
  int row = 0;
  for (const Sample& s : samples) {
    const SE3 T = deflected_pose(model, s.q);
    g.segment<3>(row) = T.p;
    if (s.has_orientation) g.segment<3>(row + 3) = w * so3_log<double>(Eigen::Matrix3d(s.R.transpose() * T.R));
    row += rows_per(s);
  }
}

std::vector<int> selection(const Problem& pr, const CalibrationOptions& o) {
  const DhRobot& r = pr.robot;
  const std::vector<std::string> names = pr.names();
  std::vector<int> sel;
  if (!o.parameters) {
    for (int i = 0; i < r.nrows(); ++i)
      for (int k = 0; k < 4; ++k) sel.push_back(DhRobot::kRowParameters * i + k);
    for (int k = 0; k < 3; ++k) sel.push_back(DhRobot::kRowParameters * r.nrows() + DhRobot::kFrameParameters + k);
    for (int k = 0; k < pr.nc(); ++k) sel.push_back(pr.np() + k);
    return sel;
  }
  if (o.parameters->empty()) throw ArgumentError(std::string(kFn) + ": the parameter list is empty: nothing to identify");
  for (const std::string& want : *o.parameters) {
    const auto it = std::find(names.begin(), names.end(), want);
    if (it == names.end()) {
      if (!pr.compliance && want.rfind("k_", 0) == 0)
        throw ArgumentError(std::string(kFn) + ": parameter '" + want + "' is a joint stiffness: give the joints' "
                            "compliance (inertias and a starting stiffness) to identify it");
      throw ArgumentError(std::string(kFn) + ": unknown parameter '" + want + "' (the robot's: theta_offset[i], d[i], "
                          "a[i], alpha[i], beta[i] for rows i = 1.." + std::to_string(r.nrows()) +
                          ", base.x .. base.rz, tool.x .. tool.rz" +
                          (pr.compliance ? ", k_axis[j], k_tilt[j] for joints j = 1.." + std::to_string(r.njoints()) : "") + ")");
    }
    const int k = static_cast<int>(it - names.begin());
    if (std::find(sel.begin(), sel.end(), k) != sel.end())
      throw ArgumentError(std::string(kFn) + ": parameter '" + want + "' is named twice");
    sel.push_back(k);
  }
  return sel;
}

void check_samples(const DhRobot& nominal, const Eigen::MatrixXd& q_samples, Eigen::Index K) {
  if (q_samples.cols() != nominal.njoints())
    throw ArgumentError(std::string(kFn) + ": q_samples has " + std::to_string(q_samples.cols()) + " columns, the robot " +
                        std::to_string(nominal.njoints()) + " joints");
  if (q_samples.rows() != K || K == 0)
    throw ArgumentError(std::string(kFn) + ": " + std::to_string(q_samples.rows()) + " joint samples for " +
                        std::to_string(K) + " measurements (one row each, at least one)");
  for (Eigen::Index k = 0; k < K; ++k)
    if (!q_samples.row(k).allFinite())
      throw ArgumentError(std::string(kFn) + ": q_samples row " + std::to_string(k) + " is not finite");
}

}  // namespace calibration_detail

using namespace calibration_detail;

namespace {

Eigen::MatrixXd jacobian_of(const Problem& pr, const Eigen::VectorXd& q, bool orientation) {
  if (q.size() != pr.robot.njoints())
    throw ArgumentError("identification_jacobian: q has size " + std::to_string(q.size()) + ", the robot has " +
                        std::to_string(pr.robot.njoints()) + " joints");
  if (pr.compliance) pr.compliance->check(pr.robot, "identification_jacobian");
  Sample s;
  s.q = q;
  s.has_orientation = orientation;
  const Eigen::VectorXd P = pr.start();
  std::vector<int> cols(static_cast<std::size_t>(pr.size()));
  for (int k = 0; k < pr.size(); ++k) cols[static_cast<std::size_t>(k)] = k;
  Eigen::VectorXd g(rows_per(s));
  Eigen::MatrixXd J(rows_per(s), pr.size());
  if (orientation)  // the rotation relative to the tool's own: log(R^T R(p))
    s.R = pr.compliance ? dh_deflected_pose<double>(pr.robot, *pr.compliance, Eigen::VectorXd(P.head(pr.np())),
                                                    Eigen::VectorXd(P.tail(pr.nc())), q).R
                        : pr.robot.pose(q).R;
  evaluate(pr, P, s, 1.0, cols, g, J);
  // d/dk = d/dc dc/dk, c = 1/k
  for (int k = pr.np(); k < pr.size(); ++k) J.col(k) *= -P[k] * P[k];
  return J;
}

}  // namespace

Eigen::MatrixXd identification_jacobian(const DhRobot& robot, const Eigen::VectorXd& q, bool orientation) {
  return jacobian_of(Problem{robot, nullptr}, q, orientation);
}

Eigen::MatrixXd identification_jacobian(const DhRobot& robot, const DhCompliance& compliance, const Eigen::VectorXd& q,
                                        bool orientation) {
  return jacobian_of(Problem{robot, &compliance}, q, orientation);
}

}  // namespace flexdyn
