// The generalized forces of a ContactModel's inputs (contact/contact_joint_forces.hpp).
#include "flexdyn/contact/contact_joint_forces.hpp"

#include "flexdyn/compliant/dynamics.hpp"

namespace flexdyn {

const Eigen::VectorXd& contact_joint_forces(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& v, const Eigen::VectorXd& u, const char* fn) {
  if (u.size() != m.nu() || !u.allFinite())
    throw ArgumentError(std::string(fn) + ": the inputs u must have size " + std::to_string(m.nu()) +
                        (m.compliance ? " (the compliant robot's motor inputs)" : "") + " and be finite, got size " +
                        std::to_string(u.size()));
  if (!m.compliance) {
    cd.tau = u;
    return cd.tau;
  }
  compliant_generalized_forces<double>(*m.compliance, m.robot, q, v, u, cd.tau);
  return cd.tau;
}

}  // namespace flexdyn
