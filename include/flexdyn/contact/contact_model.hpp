// ContactModel: a robot (an ordinary Model, fixed or floating base) and its contacts with the
// world (contact/contact.hpp). What the robot touches, not what it is doing: the modes (open,
// stick, slide) are arguments of the algorithms and the state of the hybrid simulation.
// A robot with compliant joints (compliant/model.hpp) touches the world through its augmented
// tree: `robot` is that tree, `compliance` the CompliantModel whose springs, dampers and rotors
// load it (contact/contact_joint_forces.hpp), and the inputs are its motor inputs.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "flexdyn/compliant/model.hpp"
#include "flexdyn/contact/contact.hpp"
#include "flexdyn/model/model.hpp"

namespace flexdyn {

class ContactModel {
 public:
  Model robot;
  std::vector<Contact> contacts;
  std::vector<int> frame_ids;  ///< per contact: the model frame it is attached to
  /// Per contact: placement of the contact frame in its joint's frame (frame placement * point).
  AlignedVector<SE3> joint_placement;
  std::vector<int> joint;      ///< per contact: the joint that carries it
  std::vector<Eigen::Matrix3d> basis;  ///< per contact: [t1 t2 n] (contact_basis), in its surface's axes
  /// Per contact: the joint carrying its surface (0: the world) and the surface frame's placement
  /// in that joint's frame (identity for the world).
  std::vector<int> surface_joint;
  AlignedVector<SE3> surface_placement;
  /// Per dof of v: the dof before it on its path to the root (-1: none), for the tree-sparse
  /// factorization of the joint-space inertia (RBDA §6.5).
  std::vector<int> dof_parent;
  /// Dofs whose velocities an impact leaves unchanged (ascending): joints held by actuators that
  /// are rigid over the instant of impact (seed 002 eq 35: the legs' extensions and the hip angle
  /// locked at heel strike). The impulses that hold them are internal; empty: every joint is free.
  std::vector<int> impact_locked_dofs;
  /// The compliant-jointed robot whose augmented tree `robot` is; null for a rigid robot.
  std::shared_ptr<const CompliantModel> compliance;

  explicit ContactModel(const Model& robot);
  /// A compliant-jointed robot: contacts go on its links' frames (they keep their names in the
  /// augmented tree), its states are the augmented (q, v), its inputs u the motor inputs (size
  /// cm.nu()). Impacts reach only the touching link, the bodies rigidly joined to it and
  /// the rotors it carries: a joint spring carries no impulse.
  explicit ContactModel(const CompliantModel& cm);

  /// Adds a contact; returns its index. ArgumentError naming the contact for a missing frame or
  /// surface frame, a surface on the contact's own link, a flat contact on a surface link, a
  /// repeated name, a zero or non-finite normal, mu < 0, e outside [0, 1] or non-finite values.
  int add_contact(const Contact& c);
  /// The index of the contact named `name` (ArgumentError listing the contacts when missing).
  int contact_id(const std::string& name) const;
  /// Holds the dofs of joint `joint` through impacts (impact_locked_dofs). ArgumentError naming the
  /// joint when the model has none of that name, or when it is the root joint of a floating base.
  void lock_at_impact(const std::string& joint);

  int ncontacts() const { return static_cast<int>(contacts.size()); }
  int nq() const { return robot.nq; }
  int nv() const { return robot.nv; }
  /// Inputs: generalized forces (zero on a floating base's dofs, as a user sets them); with
  /// compliant joints, the CompliantModel's motor inputs.
  int nu() const { return compliance ? compliance->nu() : robot.nv; }
  /// Constraint rows of a mode vector (one mode per contact).
  int rows(const std::vector<ContactMode>& modes) const;
  /// ArgumentError naming fn unless modes has one entry per contact and no Flat contact slides.
  void check_modes(const std::vector<ContactMode>& modes, const std::string& fn) const;
};

}  // namespace flexdyn
