// Internal: what the contact algorithms share (contact_kinematics.cpp, contact_dynamics.cpp). Not
// installed.
#pragma once
#include "flexdyn/contact/contact_kinematics.hpp"

namespace flexdyn {
namespace detail {

/// ArgumentError naming fn unless cd fits m and q (and v) have the model's sizes and are finite.
void check_contact_state(const ContactModel& m, const ContactData& cd, const Eigen::VectorXd& q,
                         const Eigen::VectorXd* v, const char* fn);
/// The rows of `modes` (cd.J, cd.Jf, cd.drift, cd.first_row, cd.gap, cd.velocity) from the
/// kinematics in cd.robot: oMi, v and a (the accelerations at zero joint acceleration, without
/// gravity). The modes are checked by the caller.
void fill_contact_rows(const ContactModel& m, ContactData& cd, const std::vector<ContactMode>& modes);

}  // namespace detail
}  // namespace flexdyn
