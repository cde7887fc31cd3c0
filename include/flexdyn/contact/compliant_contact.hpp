// Compliant contact (what MuJoCo and Drake users know): every point contact is a nonlinear
// spring-damper against its plane, no modes and no impacts. With the penetration d = max(0, -gap)
// and its rate d_dot = -v_n:
//   normal      f_n = k d^1.5 (1 + 1.5 alpha d_dot), clamped at 0 (the ground does not pull)
//               (Hunt and Crossley 1975: a Hertz spring whose damping vanishes with the penetration,
//               so the force starts and ends at zero; the restitution is about 1 - alpha v_impact)
//   tangential  f_t = -mu f_n v_t / sqrt(|v_t|^2 + v_s^2) (Coulomb, regularised over the stiction
//               speed v_s: a block below its friction angle creeps at v_s tan(theta) /
//               sqrt(mu^2 - tan^2 theta) instead of sticking)
// with each contact's stiffness k, dissipation alpha and stiction_speed v_s (contact/contact.hpp).
// As k grows the motion and forces converge to the rigid formulation's (tests/cpp/contact).
#pragma once
#include "flexdyn/contact/contact_data.hpp"

namespace flexdyn {

/// Every contact's force at (q, v) (cd.normal_force, cd.tangential_force, cd.gap, cd.velocity)
/// and the external forces they put on the joints (cd.fext, per joint in its frame). Flat contacts
/// are refused (ArgumentError: model a sole by its corner points).
const AlignedVector<Vector6<double>>& compliant_contact_forces(const ContactModel& m, ContactData& cd,
                                                               const Eigen::VectorXd& q, const Eigen::VectorXd& v);
/// The accelerations under the compliant contact forces: aba(q, v, tau, fext) (cd.ddq).
const Eigen::VectorXd& compliant_contact_dynamics(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                                  const Eigen::VectorXd& v, const Eigen::VectorXd& tau);

}  // namespace flexdyn
