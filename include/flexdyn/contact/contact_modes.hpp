// The mode logic of rigid contact (seed 002's hybrid walkers; SPEC §3): which contacts are open,
// sticking or sliding, decided from the rigid forces (contact/contact_dynamics.hpp) and changed one
// at a time until they are consistent:
//   a closed contact pulls (lambda_n < 0)              -> open   (lift-off)
//   a sticking point leaves its cone |lambda_t| > mu lambda_n -> slide, against its tangential force
//   a point sliding from rest (|v_t| ~ 0) whose friction would drive it backwards -> slide the
//                                   other way; when that goes backwards too -> stick
//   an open point on its plane (|gap|, v_n small) would accelerate into it -> stick (slide when it
//                                                                      moves along the plane)
// and the impact of a touchdown: the contact closes (sticks; slides when mu = 0), the impact map
// applied, contacts whose impulse pulls released, sticking points whose impulse leaves the cone
// slide (along their velocity before the impact), contacts that bounce off (restitution) open.
// An impact whose bounce, e times the landing speed, would be slower than rest_speed is plastic.
// The landing point is never released (it would go on into its plane): where sticking would pull,
// it slides. A grazing landing, no faster than rest_speed, releases no other contact (an impulse
// that small cannot unload a contact that carries a finite force), and if the grazing point itself
// would have to pull it does not land: no change, v unchanged.
// A mode set that comes back, or more changes than ContactOptions::max_mode_changes, is a
// SimulationError naming the contacts: the rigid problem has no consistent solution there
// (Painleve-type inconsistency, or friction that cannot decide between stick and slip).
#pragma once
#include <string>
#include <vector>

#include "flexdyn/contact/contact_dynamics.hpp"

namespace flexdyn {

struct ContactModeChange {
  int contact = 0;
  ContactMode from = ContactMode::Open, to = ContactMode::Open;
  std::string cause;
};

/// Changes `modes` (one per contact) until the forces at (q, v, tau) are consistent; returns the
/// changes in order. cd holds the consistent forces and accelerations afterwards.
std::vector<ContactModeChange> consistent_modes(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                                const Eigen::VectorXd& v, const Eigen::VectorXd& tau,
                                                std::vector<ContactMode>& modes,
                                                const ContactOptions& opt = ContactOptions());

/// Touchdown of contact k at (q, v_before): the impact (see above). Returns the velocity after it
/// (cd.v_after, cd.lambda the impulses of the final modes) and the mode changes, the touchdown first.
std::vector<ContactModeChange> resolve_impact(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                              const Eigen::VectorXd& v_before, std::vector<ContactMode>& modes,
                                              int k, const ContactOptions& opt = ContactOptions());

}  // namespace flexdyn
