// Compliant contact forces and dynamics (contact/compliant_contact.hpp).
#include "flexdyn/contact/compliant_contact.hpp"

#include <cmath>

#include "contact_rows.hpp"
#include "flexdyn/algorithm/aba.hpp"
#include "flexdyn/algorithm/kinematics.hpp"

namespace flexdyn {

const AlignedVector<Vector6<double>>& compliant_contact_forces(const ContactModel& m, ContactData& cd,
                                                               const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  detail::check_contact_state(m, cd, q, &v, "compliant_contact_forces");
  contact_gaps(m, cd, q, v);  // placements, gaps and point velocities
  for (auto& f : cd.fext) f.setZero();
  for (int k = 0; k < m.ncontacts(); ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const Contact& c = m.contacts[ks];
    if (c.type != ContactType::Point)
      throw ArgumentError("compliant_contact_forces: contact '" + c.name +
                          "' is flat; the compliant formulation takes points (model the sole by its corners)");
    cd.normal_force[k] = 0;
    cd.tangential_force.row(k).setZero();
    const double d = -cd.gap[k];
    if (!(d > 0)) continue;
    const double d_dot = -cd.velocity(k, 2);
    const double fn = std::max(0.0, c.stiffness * d * std::sqrt(d) * (1 + 1.5 * c.dissipation * d_dot));
    const Eigen::Vector2d vt = cd.velocity.row(k).head<2>().transpose();
    const Eigen::Vector2d ft = -c.friction * fn * vt / std::sqrt(vt.squaredNorm() + c.stiction_speed * c.stiction_speed);
    cd.normal_force[k] = fn;
    cd.tangential_force.row(k) = ft.transpose();
    // the force on the point, world axes, as a spatial force on its joint (joint frame, at its
    // origin); the opposite force on the surface's link at the same point
    const detail::PointMotion pm = detail::point_motion(m, cd.robot, k, false, false);
    const Eigen::Vector3d f_world = pm.B * Eigen::Vector3d(ft[0], ft[1], fn);
    for (const auto& [j, sign] : {std::pair<int, double>{m.joint[ks], 1.0}, {m.surface_joint[ks], -1.0}}) {
      if (j == 0) continue;  // the world
      const SE3& oMj = cd.robot.oMi[static_cast<std::size_t>(j)];
      const Eigen::Vector3d f = sign * (oMj.R.transpose() * f_world);
      const Eigen::Vector3d p = oMj.R.transpose() * (pm.p - oMj.p);
      cd.fext[static_cast<std::size_t>(j)].head<3>() += f;
      cd.fext[static_cast<std::size_t>(j)].tail<3>() += p.cross(f);
    }
  }
  return cd.fext;
}

const Eigen::VectorXd& compliant_contact_dynamics(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                                  const Eigen::VectorXd& v, const Eigen::VectorXd& tau) {
  if (tau.size() != m.nv() || !tau.allFinite())
    throw ArgumentError("compliant_contact_dynamics: tau must have size " + std::to_string(m.nv()) + " and be finite");
  compliant_contact_forces(m, cd, q, v);
  cd.ddq = aba(m.robot, cd.robot, q, v, tau, cd.fext);
  return cd.ddq;
}

}  // namespace flexdyn
