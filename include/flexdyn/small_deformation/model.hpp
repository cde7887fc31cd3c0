// The seed's small-deformation formulation of a compliant robot (SPEC §1.3-1.4,
// seed ch. 7-8), built from a CompliantModel whose joints are all compliant.
//
// Frames. Every joint gets an axis frame: its URDF joint frame turned so that
// the joint axis is z (R_axis, the identity when the axis is +z). Link i's
// frame is the axis frame of joint i moving with the link, so the link pose is
//   L_i = L_p  C_i  D_i  Rz(q_i),      D_i = (1 + [delta_i x], d_i)
// with C_i = (R_i, p_i) the joint placement between axis frames and the
// deformation D_i first order in the rotation (the seed's z + delta x z).
// The deformation (d_i, delta_i) is expressed in the axis frame of joint i.
//
// State, 7 numbers per joint i (block 7 (i - 1)):  [q_i, d_i (3), delta_i (3)]
// and the same layout for the rates (q_i_dot, d_i_dot, delta_i_dot), where
//   - gear drive: q_i is the motor-side angle (rotor angle theta = N q) and
//     delta_i,z the twist of the gear spring (with backlash);
//   - direct drive and passive joints: q_i is the link's angle about the axis
//     and delta_i,z = 0 (the axial rotation is free: no axial spring).
// Links are free bodies tied by the joint springs; the rotor of a gear-driven
// joint spins on the link that carries it (massless, inertia symmetric about
// its axis), so each link's accelerations follow from the forces on it alone
// (small_deformation/dynamics.hpp).
#pragma once
#include <string>
#include <vector>

#include "flexdyn/compliant/model.hpp"
#include "flexdyn/spatial/sparse_constant.hpp"

namespace flexdyn {

struct SmallDeformationJoint {
  int parent = 0;                     ///< joint carrying the parent link (0: the base)
  DriveType drive = DriveType::Gear;
  ConstMat3 R;                        ///< axis frame of the joint in the parent's axis frame
  ConstVec3 p_hat;                    ///< joint origin, parent-side, in the joint's axis frame (R^T p)
  Eigen::Matrix3d R_axis = Eigen::Matrix3d::Identity();  ///< axis frame in the URDF joint frame

  // the link (axis-frame coordinates)
  double inv_mass = 0;
  ConstVec3 com;
  ConstMat3 inertia;           ///< about the centre of mass, with the rotors the link carries
  ConstMat3 inv_inertia_fd;    ///< inverse of inertia minus the carried rotors' spin inertia
  ConstMat3 inv_inertia_id;    ///< inverse of inertia (carried rotors prescribed)

  // the spring-dashpot, negated (moment and force on the link = K d + B d_dot)
  ConstMat3 neg_K_t, neg_B_t, neg_K_r, neg_B_r;
  CompliantJointParams params;
  double axial_stiffness = 0, axial_damping = 0;  ///< z^T K_r z, z^T B_r z (axis frame)

  // the rotor (gear drive)
  ConstVec3 rotor_axis;        ///< rotor axis in the parent's axis frame (R e_z)
  double rotor_Ia = 0, inv_rotor_Ia = 0;
  double gear_ratio = 1, inv_gear_ratio = 1;
  double rotor_Ia_N = 0;       ///< Ia N: rotor spin momentum per unit q_dot
  double rotor_damping_N = 0;  ///< b N: rotor damping torque per unit q_dot
};

struct SmallDeformationModel {
  CompliantModel compliant;  ///< the same robot in the exact formulation (state conversions, energy)
  std::vector<SmallDeformationJoint> joints;  ///< index 0: the base (unused)
  Eigen::Vector3d base_acceleration = Eigen::Vector3d::Zero();  ///< -gravity (seed: v0_dot = [0 0 g])
  bool has_direct_drive = false;

  int n() const { return static_cast<int>(joints.size()) - 1; }
  int nx() const { return 7 * n(); }  ///< size of the state (and of its rate)
  int nq() const { return nx(); }     ///< the state x is the model's configuration q
  int nv() const { return nx(); }     ///< and its rate xd the velocity v
  int nu() const { return n(); }      ///< motor inputs: one per joint

  /// Throws ModelError naming the joint if the model has a rigid joint, a non-revolute
  /// compliant joint, or a rotor inertia that is not symmetric about the joint axis.
  explicit SmallDeformationModel(const CompliantModel& cm);

  /// Small-deformation state with zero deformation at the rigid configuration (q, q_dot).
  Eigen::VectorXd undeformed_state(const Eigen::VectorXd& q_rigid) const;
  Eigen::VectorXd undeformed_rate(const Eigen::VectorXd& v_rigid) const;
};

}  // namespace flexdyn
