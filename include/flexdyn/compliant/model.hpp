// A robot whose joints may be compliant (SPEC §1.3-1.4), built from a rigid
// Model and per-joint CompliantJointParams.
//
// Exact (finite-rotation) formulation. A compliant revolute joint i between
// link p and link i is replaced in an augmented kinematic tree by
//   - a free-flyer joint carrying link i, placed at the joint's placement P_i:
//     its coordinates X_i = (R_X, p_X) are the full pose of link i relative to
//     the parent-side joint frame C_i = frame(p) * P_i;
//   - for gear drive, a revolute "rotor" joint about the same axis, child of
//     link p at P_i, carrying the rotor inertia; its coordinate is the rotor
//     angle theta_i (motor-side joint angle q_i = theta_i / N).
// The link pose is L_i = C_i D_i J(q_i) (deformation first, then the joint
// rotation about the deformed axis, as the seed's kinematics z + delta x z):
// the deformation is D_i = X_i J(q_i)^{-1} = (R_D, d) with rotational
// deformation delta = log(R_D) and translational deformation d (frame C_i).
// Springs and dampers act on (d, delta) (compliance/joint_spring.hpp); their
// generalized forces drive the augmented tree, whose forward dynamics is the
// ordinary O(n) articulated-body algorithm: links are free bodies tied by
// springs, rotors are coupled gyroscopically to the link that carries them.
// Rigid joints stay ordinary joints of the augmented tree. A compliant prismatic joint (gear drive:
// a rotor on a lead screw, N rad/m) has J(q) = (1, a q); its gear spring is the axial component of
// the translational spring (compliance/joint_spring.hpp, prismatic_joint_spring).
#pragma once
#include <cmath>
#include <vector>

#include "flexdyn/compliance/joint_compliance.hpp"
#include "flexdyn/model/model.hpp"

namespace flexdyn {

struct CompliantModel {
  Model rigid;      ///< the robot with every joint rigid (as loaded from URDF)
  Model augmented;  ///< the tree the dynamics run on (see above)

  /// Per rigid joint (index 0: universe): is it compliant, and its parameters.
  std::vector<bool> compliant;
  std::vector<CompliantJointParams> params;
  /// Per rigid joint: the augmented joint carrying its link, and its rotor joint (-1: none;
  /// direct-drive and passive compliant joints have no rotor).
  std::vector<int> link_joint, rotor_joint;

  int nq() const { return augmented.nq; }
  int nv() const { return augmented.nv; }
  /// Number of motor inputs: one per rigid degree of freedom (rotor torque for gear drive,
  /// axial torque for direct drive, joint torque for rigid joints, ignored for passive joints).
  int nu() const { return rigid.nv; }

  /// Builds the model; `spec[i]` for rigid joint i (size rigid.njoints, index 0 ignored),
  /// `is_compliant[i]` says which joints are compliant.
  CompliantModel(const Model& rigid_model, const std::vector<bool>& is_compliant,
                 const std::vector<CompliantJointParams>& spec)
      : rigid(rigid_model), compliant(is_compliant), params(spec) {
    const int nj = rigid.njoints;
    if (static_cast<int>(compliant.size()) != nj || static_cast<int>(params.size()) != nj)
      throw ModelError("CompliantModel: expected one entry per joint (" + std::to_string(nj) +
                       " including the universe), got " + std::to_string(compliant.size()) + " and " +
                       std::to_string(params.size()));
    augmented.name = rigid.name;
    augmented.gravity = rigid.gravity;
    link_joint.assign(nj, 0);
    rotor_joint.assign(nj, -1);
    for (int i = 1; i < nj; ++i) {
      const auto& jm = rigid.joints[i];
      const int parent = link_joint[rigid.parents[i]];
      const std::string& name = rigid.names[i];
      if (!compliant[i]) {
        if (params[i].has_friction())
          throw ModelError("joint '" + name + "' is rigid: rotor and joint friction are modelled on compliant "
                           "joints (make the joint compliant, or add its friction torque to the input)");
        link_joint[i] = augmented.add_joint(parent, jm, rigid.placements[i], name);
        copy_limits(i, link_joint[i]);
      } else {
        const bool prismatic = jm.type == JointType::Prismatic;
        if (jm.type != JointType::Revolute && jm.type != JointType::RevoluteUnbounded && !prismatic)
          throw ModelError("joint '" + name + "': only revolute and prismatic joints can be compliant (got " +
                           joint_type_name(jm.type) + ")");
        const CompliantJointParams& p = params[i];
        p.validate(name);
        if (prismatic && p.drive != DriveType::Gear)
          throw ModelError("joint '" + name + "': a compliant prismatic joint needs gear drive (a rotor on a lead "
                           "screw, gear_ratio in rad/m); direct-drive and passive prismatic joints are not supported");
        if (p.drive == DriveType::Gear) {
          rotor_joint[i] = augmented.add_joint(
              parent, JointModelTpl<double>::make(JointType::Revolute, jm.axis), rigid.placements[i],
              name + "/rotor");
          augmented.append_body(rotor_joint[i], Inertia(0.0, Vector3<double>::Zero(), p.rotor_inertia));
        } else {
          p.check_isotropic_tilt(jm.axis, name);
        }
        link_joint[i] = augmented.add_joint(
            parent, JointModelTpl<double>::make(JointType::FreeFlyer, Vector3<double>::UnitZ()),
            rigid.placements[i], name);
      }
      augmented.append_body(link_joint[i], rigid.inertias[i]);
    }
    for (int f = 1; f < rigid.nframes(); ++f) {
      if (rigid.frames[f].type == FrameType::Joint) continue;  // add_joint made them
      FrameTpl<double> fr = rigid.frames[f];
      fr.parent_joint = link_joint[fr.parent_joint];
      augmented.add_frame(fr);
    }
    check_free_bodies();
  }

  /// Augmented configuration with zero deformation at rigid configuration q_rigid
  /// (rotor angles theta = N q, link poses X = J(q)).
  Eigen::VectorXd undeformed_configuration(const Eigen::VectorXd& q_rigid) const;
  /// Augmented velocity with zero deformation rate at rigid velocity v_rigid.
  Eigen::VectorXd undeformed_velocity(const Eigen::VectorXd& q_rigid, const Eigen::VectorXd& v_rigid) const;

 private:
  /// The link of a compliant joint is a free body held by the joint's springs: its articulated
  /// inertia (its own body and the rigid joints below it) must be positive definite, or every
  /// forward-dynamics call fails. ModelError naming the first joint whose link is not.
  void check_free_bodies() const;

  void copy_limits(int rigid_joint, int aug_joint) {
    const auto& jr = rigid.joints[rigid_joint];
    const auto& ja = augmented.joints[aug_joint];
    for (int k = 0; k < jr.nq(); ++k) {
      augmented.lower_position_limit[ja.idx_q + k] = rigid.lower_position_limit[jr.idx_q + k];
      augmented.upper_position_limit[ja.idx_q + k] = rigid.upper_position_limit[jr.idx_q + k];
    }
    for (int k = 0; k < jr.nv(); ++k) {
      augmented.velocity_limit[ja.idx_v + k] = rigid.velocity_limit[jr.idx_v + k];
      augmented.effort_limit[ja.idx_v + k] = rigid.effort_limit[jr.idx_v + k];
      augmented.damping[ja.idx_v + k] = rigid.damping[jr.idx_v + k];
      augmented.friction[ja.idx_v + k] = rigid.friction[jr.idx_v + k];
    }
  }
};

}  // namespace flexdyn
