// The generalized forces a ContactModel's inputs put on its tree, for the contact dynamics
// (contact/contact_dynamics.hpp, contact/compliant_contact.hpp, which take them as tau):
//   rigid robot                tau = u (size nv)
//   compliant joints           tau = the joints' springs, dampers, backlash and rotor damping at
//                              (q, v), and the motor inputs u (size nu) on the rotors, links and
//                              rigid joints (compliant_generalized_forces, compliant/dynamics.hpp)
#pragma once
#include "flexdyn/contact/contact_data.hpp"

namespace flexdyn {

/// tau at (q, v) for the inputs u (cd.tau). ArgumentError naming fn when u has the wrong size
/// or non-finite entries.
const Eigen::VectorXd& contact_joint_forces(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& v, const Eigen::VectorXd& u,
                                            const char* fn = "contact_joint_forces");

}  // namespace flexdyn
