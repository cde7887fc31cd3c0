// DH robots (calibration/dh_robot.hpp): parameters, poses and the engine Model they describe.
#include "flexdyn/calibration/dh_robot.hpp"

#include <cmath>

#include "flexdyn/exception.hpp"

namespace flexdyn {

namespace {

const char* const kRowNames[DhRobot::kRowParameters] = {"theta_offset", "d", "a", "alpha", "beta"};
const char* const kFrameNames[DhRobot::kFrameParameters] = {"x", "y", "z", "rx", "ry", "rz"};

void put_frame(const SE3& T, Eigen::VectorXd& p, int at) {
  p.segment<3>(at) = T.p;
  p.segment<3>(at + 3) = so3_log<double>(T.R);
}

}  // namespace

DhRobot::DhRobot(std::vector<DhRow> rows_, DhConvention convention_, const SE3& base_, const SE3& tool_)
    : rows(std::move(rows_)), convention(convention_), base(base_), tool(tool_) {
  if (rows.empty()) throw ArgumentError("DhRobot: no rows (a DH table needs one row per joint)");
  if (njoints() == 0) throw ArgumentError("DhRobot: every row is fixed: the robot has no joint");
  const Eigen::VectorXd p = parameters();
  const std::vector<std::string> names = parameter_names();
  for (int k = 0; k < p.size(); ++k)
    if (!std::isfinite(p[k])) throw ArgumentError("DhRobot: " + names[static_cast<std::size_t>(k)] + " is not finite");
}

int DhRobot::njoints() const {
  int count = 0;
  for (const DhRow& r : rows) count += r.fixed ? 0 : 1;
  return count;
}

Eigen::VectorXd DhRobot::parameters() const {
  Eigen::VectorXd p(nparams());
  for (int i = 0; i < nrows(); ++i) {
    const DhRow& r = rows[static_cast<std::size_t>(i)];
    p.segment<kRowParameters>(kRowParameters * i) << r.theta_offset, r.d, r.a, r.alpha, r.beta;
  }
  put_frame(base, p, kRowParameters * nrows());
  put_frame(tool, p, kRowParameters * nrows() + kFrameParameters);
  return p;
}

std::vector<std::string> DhRobot::parameter_names() const {
  std::vector<std::string> names;
  for (int i = 1; i <= nrows(); ++i)
    for (const char* w : kRowNames) names.push_back(std::string(w) + "[" + std::to_string(i) + "]");
  for (const char* f : {"base", "tool"})
    for (const char* w : kFrameNames) names.push_back(std::string(f) + "." + w);
  return names;
}

DhRobot DhRobot::with_parameters(const Eigen::VectorXd& p) const {
  if (p.size() != nparams())
    throw ArgumentError("DhRobot.with_parameters: " + std::to_string(p.size()) + " parameters, the robot has " +
                        std::to_string(nparams()));
  DhRobot out = *this;
  for (int i = 0; i < nrows(); ++i) {
    DhRow& r = out.rows[static_cast<std::size_t>(i)];
    const int k = kRowParameters * i;
    r = DhRow{p[k], p[k + 1], p[k + 2], p[k + 3], p[k + 4], r.fixed};
  }
  const Eigen::VectorXd pd = p;
  out.base = detail::frame_from_parameters<double>(pd, kRowParameters * nrows());
  out.tool = detail::frame_from_parameters<double>(pd, kRowParameters * nrows() + kFrameParameters);
  return DhRobot(out.rows, out.convention, out.base, out.tool);  // checks finiteness, naming the entry
}

SE3 DhRobot::pose(const Eigen::VectorXd& q) const {
  if (q.size() != njoints())
    throw ArgumentError("DhRobot.pose: q has size " + std::to_string(q.size()) + ", the robot has " +
                        std::to_string(njoints()) + " joints");
  return dh_pose<double>(*this, parameters(), q);
}

Model DhRobot::to_model(const std::vector<Inertia>& inertias, const Inertia& payload) const {
  if (!inertias.empty() && static_cast<int>(inertias.size()) != nrows())
    throw ArgumentError("DhRobot.to_model: " + std::to_string(inertias.size()) + " inertias for " +
                        std::to_string(nrows()) + " rows (one per row, or none)");
  Model m;
  m.name = "dh_robot";
  const Eigen::VectorXd p = parameters();
  SE3 previous = base;  // the current link's frame <- the output frame of the last row
  int parent = 0, joint = 0;
  for (int i = 0; i < nrows(); ++i) {
    SE3 pre, post;
    dh_row_factors<double>(convention, p, i, pre, post);
    if (rows[static_cast<std::size_t>(i)].fixed) {
      previous = previous * pre * post;
    } else {
      parent = m.add_joint(parent, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()),
                           previous * pre, "joint" + std::to_string(++joint));
      previous = post;
    }
    // the body is given in row i's DH frame; a fixed first row's body is part of the ground
    if (!inertias.empty() && parent > 0) m.append_body(parent, inertias[static_cast<std::size_t>(i)], previous);
  }
  if (payload.mass > 0) {
    if (parent == 0) throw ArgumentError("DhRobot.to_model: a payload needs a joint to carry it");
    m.append_body(parent, payload, previous * tool);
  }
  FrameTpl<double> f;
  f.name = "tool";
  f.parent_joint = parent;
  f.placement = previous * tool;
  f.type = FrameType::Operational;
  m.add_frame(f);
  return m;
}

}  // namespace flexdyn
