// Scratch and results of the contact algorithms (contact/contact_kinematics.hpp,
// contact/contact_dynamics.hpp) for one ContactModel. Rows are those of the last call's modes, in
// contact order (contact/contact.hpp gives each contact's rows).
#pragma once
#include <vector>

#include "flexdyn/contact/contact_model.hpp"
#include "flexdyn/model/data.hpp"

namespace flexdyn {

struct ContactData {
  Data robot;
  Eigen::VectorXd gap;              ///< per contact: n . p - offset (m), contact_gaps
  Eigen::MatrixXd velocity;         ///< per contact (row): the point's velocity (t1, t2, n), contact_gaps with v
  Eigen::MatrixXd J;                ///< constraint rows x nv (J v: the rows' velocities)
  Eigen::MatrixXd Jf;               ///< force rows x nv: the generalized contact force is Jf^T lambda
  Eigen::VectorXd drift;            ///< J_dot v: the rows' accelerations at zero joint acceleration
  std::vector<int> first_row;       ///< per contact: its first row (its rows follow; -1 when open)
  /// Per contact: the slip direction (t1, t2) a sliding contact uses while its tangential speed is
  /// below slip_speed (at the onset of slip); the hybrid simulation sets it, default (1, 0).
  std::vector<Eigen::Vector2d> slip_direction;
  // results
  Eigen::VectorXd ddq;              ///< contact_forward_dynamics
  Eigen::VectorXd lambda;           ///< forces (contact_forward_dynamics) or impulses (contact_impulse), per row
  Eigen::VectorXd v_after;          ///< contact_impulse
  int rank = 0;                     ///< rank of the rows' Delassus matrix J M^-1 Jf^T in the last solve
  /// Per contact: the normal force (impulse) and the tangential one (t1, t2) of the last solve,
  /// for a flat contact the resultant's components in the plane's basis [t1 t2 n].
  Eigen::VectorXd normal_force;
  Eigen::MatrixXd tangential_force;
  Eigen::MatrixXd M;                ///< the joint-space inertia of the last solve
  // scratch of the solves: M's tree-sparse L^T D L factors, M^-1 Jf^T, the Delassus matrix
  Eigen::MatrixXd LD, MinvJft, G;
  Eigen::VectorXd a0, rhs;
  AlignedVector<Vector6<double>> fext;  ///< compliant_contact_forces: per joint, in its frame
  Eigen::VectorXd tau;              ///< contact_joint_forces

  explicit ContactData(const ContactModel& m);
  bool fits(const ContactModel& m) const {
    return robot.fits(m.robot) && gap.size() == m.ncontacts() && ddq.size() == m.nv();
  }
};

}  // namespace flexdyn
