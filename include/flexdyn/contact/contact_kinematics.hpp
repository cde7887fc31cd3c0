// Contact kinematics (contact/contact.hpp): gaps, point velocities, and the constraint rows of a
// set of modes with their drift J_dot v, for the rigid formulation and the event functions of the
// hybrid simulation.
#pragma once
#include "flexdyn/contact/contact_data.hpp"

namespace flexdyn {

/// Below this tangential speed (m/s) a sliding contact slides along cd.slip_direction.
constexpr double kSlipSpeed = 1e-9;

/// cd.gap: n . p - offset of every contact point (flat: of its frame origin) at q.
const Eigen::VectorXd& contact_gaps(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q);
/// cd.gap and cd.velocity (per contact: the point's velocity in its basis (t1, t2, n)) at (q, v).
const Eigen::VectorXd& contact_gaps(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& v);

/// The rows of `modes` at (q, v): cd.J, cd.Jf, cd.drift, cd.first_row (and cd.gap, cd.velocity).
/// Stick rows: Jf = J. A sliding point's row: J = n^T J_p, Jf = (n - mu s)^T J_p, s its slip
/// direction in the plane (of its velocity, or cd.slip_direction below kSlipSpeed).
void contact_rows(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                  const std::vector<ContactMode>& modes);

}  // namespace flexdyn
