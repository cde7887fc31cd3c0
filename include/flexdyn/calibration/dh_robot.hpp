// A serial robot described by Denavit-Hartenberg rows, for kinematic calibration (issue 18;
// SPEC §5, seed 004 eqs 2.1-2.4). Every row i carries five parameters (theta_offset, d, a, alpha,
// beta) in rad and m, and joint i turns about its row's z axis by q_i:
//   standard (seed eq 2.1, with Hayati's beta, eq 2.4):
//     T_i = Rz(theta_offset + q_i) Tz(d) Tx(a) Rx(alpha) Ry(beta)
//   modified (Craig), beta about the y axis before the joint:
//     T_i = Rx(alpha) Tx(a) Ry(beta) Rz(theta_offset + q_i) Tz(d)
// and the tool pose is  base T_1 ... T_n tool.  beta = 0 is the plain convention; Hayati's beta
// describes near-parallel consecutive axes, whose common normal (and so d) is ill-defined.
// A fixed row has no joint (q_i = 0 always): a constant transform between two joints, such as
// row 4 of the seed's 7-row Meca500 table (Tables 4.1-4.2), whose actual alpha = -0.004 does not
// fold into its neighbours. q has one entry per joint row (njoints()), in row order.
// The base and tool transforms take six parameters each: a translation (m) and a rotation vector
// (rad). The flat parameter vector is [row 1 (5), ..., row n (5), base (6), tool (6)], with names
// ("theta_offset[1]", "d[1]", ..., "base.x", ..., "tool.rz"). dh_pose is templated on the scalar,
// so the autodiff scalar gives the identification Jacobian exactly.
#pragma once
#include <string>
#include <vector>

#include "flexdyn/model/model.hpp"
#include "flexdyn/spatial/so3.hpp"

namespace flexdyn {

enum class DhConvention { Standard, Modified };

struct DhRow {
  double theta_offset = 0;  ///< rad
  double d = 0;             ///< m
  double a = 0;             ///< m
  double alpha = 0;         ///< rad
  double beta = 0;          ///< rad: Hayati's rotation about y (0: plain DH)
  bool fixed = false;       ///< no joint: the row is a constant transform (its q is 0)
};

struct DhRobot {
  static constexpr int kRowParameters = 5;
  static constexpr int kFrameParameters = 6;

  std::vector<DhRow> rows;
  DhConvention convention = DhConvention::Standard;
  SE3 base = SE3::Identity();  ///< world <- the first row's frame
  SE3 tool = SE3::Identity();  ///< the last row's frame <- the tool

  DhRobot() = default;
  /// ArgumentError for no rows or a non-finite entry.
  DhRobot(std::vector<DhRow> rows_, DhConvention convention_, const SE3& base_ = SE3::Identity(),
          const SE3& tool_ = SE3::Identity());

  int nrows() const { return static_cast<int>(rows.size()); }
  int njoints() const;  ///< rows that are not fixed: the size of q
  int nparams() const { return kRowParameters * nrows() + 2 * kFrameParameters; }
  /// The flat parameter vector (see the header comment) and the names of its entries.
  Eigen::VectorXd parameters() const;
  std::vector<std::string> parameter_names() const;
  /// A copy with the parameters p (size nparams; ArgumentError naming the entry if not finite).
  DhRobot with_parameters(const Eigen::VectorXd& p) const;

  /// The tool pose at joint angles q (size njoints()).
  SE3 pose(const Eigen::VectorXd& q) const;

  /// The robot as an engine Model: revolute joints "joint1".. "jointn", one per joint row (its
  /// frame is the row's DH frame before the joint turns), row i's body in row i's frame (inertias:
  /// one per row, or none for a kinematic model of massless links; a fixed row's body joins the
  /// previous joint's link), a frame "tool", and (payload, optional) a body at the tool frame. Its
  /// forward kinematics reproduce pose(q).
  Model to_model(const std::vector<Inertia>& inertias = {}, const Inertia& payload = Inertia()) const;
};

namespace detail {
template <typename S>
SE3Tpl<S> rotation_about(int axis, const S& angle) {
  using std::cos;
  using std::sin;
  Vector3<S> a = Vector3<S>::Zero();
  a[axis] = S(1);
  return SE3Tpl<S>(axis_rotation<S>(a, cos(angle), sin(angle)), Vector3<S>::Zero());
}
template <typename S>
SE3Tpl<S> translation_along(int axis, const S& length) {
  Vector3<S> p = Vector3<S>::Zero();
  p[axis] = length;
  return SE3Tpl<S>(Matrix3<S>::Identity(), p);
}
/// Six parameters (x, y, z, rotation vector) as a pose.
template <typename S>
SE3Tpl<S> frame_from_parameters(const VectorX<S>& p, int at) {
  return SE3Tpl<S>(so3_exp<S>(Vector3<S>(p.template segment<3>(at + 3))), Vector3<S>(p.template segment<3>(at)));
}
}  // namespace detail

/// Row i (0-based) split around its joint, T_i = pre Rz(q_i) post: standard pre = Rz(theta_offset),
/// post = Tz(d) Tx(a) Rx(alpha) Ry(beta) (seed eqs 2.1, 2.4); modified pre = Rx(alpha) Tx(a) Ry(beta)
/// Rz(theta_offset), post = Tz(d). The engine Model's joint frame is the one after `pre`.
template <typename S>
void dh_row_factors(DhConvention convention, const VectorX<S>& p, int row, SE3Tpl<S>& pre, SE3Tpl<S>& post) {
  using detail::rotation_about;
  using detail::translation_along;
  const int k = DhRobot::kRowParameters * row;
  const S theta = p[k], d = p[k + 1], a = p[k + 2], alpha = p[k + 3], beta = p[k + 4];
  if (convention == DhConvention::Standard) {
    pre = rotation_about<S>(2, theta);
    post = translation_along<S>(2, d) * translation_along<S>(0, a) * rotation_about<S>(0, alpha) *
           rotation_about<S>(1, beta);
  } else {
    pre = rotation_about<S>(0, alpha) * translation_along<S>(0, a) * rotation_about<S>(1, beta) *
          rotation_about<S>(2, theta);
    post = translation_along<S>(2, d);
  }
}

/// Row i's transform (0-based row, parameters p, joint angle q_i; 0 for a fixed row).
template <typename S>
SE3Tpl<S> dh_row_transform(DhConvention convention, const VectorX<S>& p, int row, const S& q_i) {
  SE3Tpl<S> pre, post;
  dh_row_factors<S>(convention, p, row, pre, post);
  return pre * detail::rotation_about<S>(2, q_i) * post;
}

/// The tool pose  base T_1(q_1) ... T_n(q_n) tool  at parameters p (size r.nparams()); q has one
/// entry per joint row.
template <typename S>
SE3Tpl<S> dh_pose(const DhRobot& r, const VectorX<S>& p, const VectorX<S>& q) {
  const int n = r.nrows();
  const int base_at = DhRobot::kRowParameters * n, tool_at = base_at + DhRobot::kFrameParameters;
  SE3Tpl<S> T = detail::frame_from_parameters<S>(p, base_at);
  for (int i = 0, j = 0; i < n; ++i)
    T = T * dh_row_transform<S>(r.convention, p, i, r.rows[static_cast<std::size_t>(i)].fixed ? S(0) : S(q[j++]));
  return T * detail::frame_from_parameters<S>(p, tool_at);
}

}  // namespace flexdyn
