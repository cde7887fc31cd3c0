// Internal: what the contact algorithms share (contact_kinematics.cpp, contact_dynamics.cpp). Not
// installed.
#pragma once
#include "flexdyn/contact/contact_kinematics.hpp"

namespace flexdyn {
namespace detail {

/// ArgumentError naming fn unless cd fits m and q (and v) have the model's sizes and are finite.
void check_contact_state(const ContactModel& m, const ContactData& cd, const Eigen::VectorXd& q,
                         const Eigen::VectorXd* v, const char* fn);
/// Contact k's point relative to its surface, world axes, from the kinematics in d (oMi; v and a
/// when asked): its position p, the surface's basis B = R_s [t1 t2 n], the gap n . (p - p_s) -
/// offset, the point's velocity relative to the surface's material point at p,
///   v_rel = p' - p_s' - w x (p - p_s),
/// and the classical acceleration of its position in the surface frame (rotated to the world),
///   a_rel = p'' - p_s'' - alpha x r - w x (p' - p_s') - w x v_rel,   r = p - p_s
/// (w, alpha: the surface's angular velocity and acceleration; for the world surface v_rel = p',
/// a_rel = p''). With d.a the accelerations at zero joint acceleration, a_rel is the rows' drift.
struct PointMotion {
  Eigen::Vector3d p, v_rel, a_rel;
  Eigen::Matrix3d B;
  double gap = 0;
};
PointMotion point_motion(const ContactModel& m, const Data& d, int k, bool velocity, bool acceleration);

/// The direction a sliding point's friction opposes: its tangential velocity's, unless that is
/// below kSlipSpeed or against the slip direction it started with (a slide from rest, or one about
/// to stop: the simulation's root at the reversal ends it; until then the friction keeps its side).
inline Eigen::Vector2d slide_direction(const Eigen::Vector2d& vt, const Eigen::Vector2d& slip) {
  return vt.norm() > kSlipSpeed && vt.dot(slip) > 0 ? Eigen::Vector2d(vt.normalized()) : Eigen::Vector2d(slip.normalized());
}

/// The rows of `modes` (cd.J, cd.Jf, cd.drift, cd.first_row, cd.gap, cd.velocity) from the
/// kinematics in cd.robot: oMi, v and a (the accelerations at zero joint acceleration, without
/// gravity). The modes are checked by the caller.
void fill_contact_rows(const ContactModel& m, ContactData& cd, const std::vector<ContactMode>& modes);

}  // namespace detail
}  // namespace flexdyn
