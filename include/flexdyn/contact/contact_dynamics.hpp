// Rigid contact dynamics (SPEC §3, seed 002 eqs 26-35) of a ContactModel for given contact modes:
// the constrained forward dynamics and the impact map. Redundant rows (four corners of a flat foot,
// a planar walker's out-of-plane rows) make the Delassus matrix J M^-1 Jf^T singular: the solves
// drop its null space (relative threshold ContactOptions::rank_tolerance) and return the
// minimum-norm forces. Neither checks the forces against the friction cone or their sign: that is
// the mode logic of the hybrid simulation (contact/contact_modes.hpp).
// (ContactOptions also carries that logic's settings.)
#pragma once
#include "flexdyn/contact/contact_kinematics.hpp"

namespace flexdyn {

struct ContactOptions {
  double rank_tolerance = 1e-10;  ///< relative eigenvalue (singular value) threshold of the Delassus matrix
  /// Baumgarte stabilisation: J a = -J_dot v - 2 alpha J v, normal rows also - beta^2 gap (0: none).
  double baumgarte_alpha = 0, baumgarte_beta = 0;
  /// contact_impulse: every restitution taken as 0 (the hybrid simulation's landings slower than
  /// rest_speed, which end a bouncing contact's infinitely many ever smaller bounces).
  bool plastic = false;
  // the mode logic (contact/contact_modes.hpp)
  double rest_speed = 1e-5;      ///< m/s: a touchdown slower than this is plastic; an open point this slow may close
  double gap_tolerance = 1e-9;   ///< m: a point this close to its plane touches it (initial state, closing)
  int max_mode_changes = 0;      ///< per resolution (0: 4 per contact + 8)
};

/// M a + h = tau + Jf^T lambda with J a = -J_dot v on the rows of `modes` (M with the model's
/// armature, h = C v + g). Returns a (cd.ddq); cd.lambda (per row), cd.normal_force,
/// cd.tangential_force, cd.rank. Pinocchio's constraintDynamics with 3-D LOCAL_WORLD_ALIGNED
/// (point) and 6-D LOCAL (flat) contacts solves the same problem.
const Eigen::VectorXd& contact_forward_dynamics(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                                const Eigen::VectorXd& v, const Eigen::VectorXd& tau,
                                                const std::vector<ContactMode>& modes,
                                                const ContactOptions& opt = ContactOptions());

/// After contact_forward_dynamics(m, cd, q, v, tau, modes) at the same state and modes: how the
/// accelerations change per unit of each column of X (nv x k generalized forces), the contact
/// forces adjusting: M^-1 X - M^-1 Jf^T (J M^-1 Jf^T)^+ J M^-1 X. The dynamics are affine in tau,
/// so a(tau + X w) = a(tau) + response w exactly; one call reuses the factors of M and of the
/// Delassus matrix instead of k more solves (output-following control's A(q)). cd's forces and
/// accelerations are left as they were. ArgumentError naming X when it is not nv x k and finite.
Eigen::MatrixXd contact_acceleration_response(const ContactModel& m, ContactData& cd, const Eigen::MatrixXd& X,
                                              const ContactOptions& opt = ContactOptions());

/// The impact map M (v+ - v-) = Jf^T Lambda, J v+ = -E J v- (E: each point's restitution on its
/// normal row, 0 on the other rows: plastic). Returns v+ (cd.v_after); the impulses in cd.lambda,
/// cd.normal_force (N s) and cd.tangential_force. With every e = 0 it is Pinocchio's impulseDynamics.
/// Dofs in m.impact_locked_dofs keep their velocities (M_ff (v+ - v-)_f = Jf_f^T Lambda on the free dofs f).
const Eigen::VectorXd& contact_impulse(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& v_before, const std::vector<ContactMode>& modes,
                                       const ContactOptions& opt = ContactOptions());

}  // namespace flexdyn
