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

/// Row i = pre_i Rz(q_i) post_i: standard pre = Rz(theta_offset), post = Tz(d) Tx(a) Rx(alpha) Ry(beta);
/// modified pre = Rx(alpha) Tx(a) Ry(beta) Rz(theta_offset), post = Tz(d).
void row_factors(DhConvention c, const DhRow& r, SE3& pre, SE3& post) {
  using detail::rotation_about;
  using detail::translation_along;
  if (c == DhConvention::Standard) {
    pre = rotation_about<double>(2, r.theta_offset);
    post = translation_along<double>(2, r.d) * translation_along<double>(0, r.a) * rotation_about<double>(0, r.alpha) *
           rotation_about<double>(1, r.beta);
  } else {
    pre = rotation_about<double>(0, r.alpha) * translation_along<double>(0, r.a) * rotation_about<double>(1, r.beta) *
          rotation_about<double>(2, r.theta_offset);
    post = translation_along<double>(2, r.d);
  }
}

}  // namespace

DhRobot::DhRobot(std::vector<DhRow> rows_, DhConvention convention_, const SE3& base_, const SE3& tool_)
    : rows(std::move(rows_)), convention(convention_), base(base_), tool(tool_) {
  if (rows.empty()) throw ArgumentError("DhRobot: no rows (a DH table needs one row per joint)");
  const Eigen::VectorXd p = parameters();
  const std::vector<std::string> names = parameter_names();
  for (int k = 0; k < p.size(); ++k)
    if (!std::isfinite(p[k])) throw ArgumentError("DhRobot: " + names[static_cast<std::size_t>(k)] + " is not finite");
}

Eigen::VectorXd DhRobot::parameters() const {
  Eigen::VectorXd p(nparams());
  for (int i = 0; i < n(); ++i) {
    const DhRow& r = rows[static_cast<std::size_t>(i)];
    p.segment<kRowParameters>(kRowParameters * i) << r.theta_offset, r.d, r.a, r.alpha, r.beta;
  }
  put_frame(base, p, kRowParameters * n());
  put_frame(tool, p, kRowParameters * n() + kFrameParameters);
  return p;
}

std::vector<std::string> DhRobot::parameter_names() const {
  std::vector<std::string> names;
  for (int i = 1; i <= n(); ++i)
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
  for (int i = 0; i < n(); ++i) {
    DhRow& r = out.rows[static_cast<std::size_t>(i)];
    const int k = kRowParameters * i;
    r = DhRow{p[k], p[k + 1], p[k + 2], p[k + 3], p[k + 4]};
  }
  const Eigen::VectorXd pd = p;
  out.base = detail::frame_from_parameters<double>(pd, kRowParameters * n());
  out.tool = detail::frame_from_parameters<double>(pd, kRowParameters * n() + kFrameParameters);
  return DhRobot(out.rows, out.convention, out.base, out.tool);  // checks finiteness, naming the entry
}

SE3 DhRobot::pose(const Eigen::VectorXd& q) const {
  if (q.size() != n())
    throw ArgumentError("DhRobot.pose: q has size " + std::to_string(q.size()) + ", the robot has " +
                        std::to_string(n()) + " joints");
  return dh_pose<double>(*this, parameters(), q);
}

Model DhRobot::to_model(const std::vector<Inertia>& inertias) const {
  if (!inertias.empty() && static_cast<int>(inertias.size()) != n())
    throw ArgumentError("DhRobot.to_model: " + std::to_string(inertias.size()) + " inertias for " +
                        std::to_string(n()) + " links (one per row, or none)");
  Model m;
  m.name = "dh_robot";
  SE3 post_previous = base;
  int parent = 0;
  for (int i = 0; i < n(); ++i) {
    SE3 pre, post;
    row_factors(convention, rows[static_cast<std::size_t>(i)], pre, post);
    parent = m.add_joint(parent, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()),
                         post_previous * pre, "joint" + std::to_string(i + 1));
    const Inertia body = inertias.empty() ? Inertia(0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero())
                                          : inertias[static_cast<std::size_t>(i)];
    m.append_body(parent, body, post);  // the body is given in row i's DH frame
    post_previous = post;
  }
  FrameTpl<double> f;
  f.name = "tool";
  f.parent_joint = parent;
  f.placement = post_previous * tool;
  f.type = FrameType::Operational;
  m.add_frame(f);
  return m;
}

}  // namespace flexdyn
