// The rigid-joint version of a closed-link graph (SPEC §1.5): a spanning tree of
// revolute joints (an ordinary Model, so every tree algorithm applies) plus one
// loop-closure constraint for every joint left out of the tree.
//
// The tree is grown breadth-first from the base, actuated joints first, so the
// actuated joints are tree coordinates whenever the graph allows it. A joint met
// from its it side is reversed in the tree (parent = it, axis -a), keeping its
// coordinate equal to the joint angle. Every link frame of the tree is the joint
// frame of the tree joint that carries it.
//
// A loop joint j between links a (ir side) and b (it side) is the 5-row constraint
//   phi_j = [ p_b - p_a ;  (R_a u1) . (R_b a) ;  (R_a u2) . (R_b a) ] = 0
// on its two joint frames (positions coincide, axes aligned; u1, u2 complete the
// axis a to an orthonormal basis). Planar mechanisms make some rows redundant: the
// solvers (closed_chain/loop_closure.hpp) work with rank-deficient constraint Jacobians.
//
// The rotors of gear joints are those of the compliant model in its rigid limit (theta = N q):
// a rotor's kinetic energy there is 1/2 I_a theta_dot^2 (no gyroscopic coupling to the link
// carrying it) and its damping torque -c theta_dot, so the tree has armature N^2 I_a on the joint's
// dof (every tree algorithm, hence the constrained dynamics, the energy and the simulations, include
// it) and the loop dynamics a viscous torque -N^2 c q_dot (rotor_damping).
#pragma once
#include <string>
#include <vector>

#include "flexdyn/closed_chain/closed_link_model.hpp"
#include "flexdyn/model/model.hpp"
#include "flexdyn/scalar/dual.hpp"

namespace flexdyn {

struct LoopClosure {
  std::string name;     ///< the graph joint it stands for
  int graph_joint = 0;
  int frame_a = 0, frame_b = 0;  ///< tree frames of the joint on its ir and it sides
  Eigen::Vector3d axis, u1, u2;  ///< joint axis and its orthonormal complement (joint frame)
};

class RigidLoopModel {
 public:
  ClosedLinkModel graph;
  Model tree;
  ModelTpl<Dual> tree_dual;  ///< for the acceleration-level terms (d/dt of J v)
  std::vector<LoopClosure> loops;
  std::vector<int> tree_joint;  ///< per graph joint: its tree joint, or -1 when it closes a loop
  std::vector<int> link_joint;  ///< per graph link: the tree joint that carries it (0: the base)
  std::vector<int> com_frame;   ///< per graph link: tree frame at its centre of mass
  std::vector<int> frame;       ///< per graph frame (ClosedLinkModel::frames): the tree frame
  std::vector<int> actuated;    ///< tree dofs of the gear and direct-drive joints, in graph order
  std::vector<int> passive;     ///< the other tree dofs
  /// Per tree dof: N^2 c of a gear joint's rotor (its viscous torque -N^2 c q_dot), else 0. The
  /// rotor's reflected inertia N^2 I_a is tree.armature.
  Eigen::VectorXd rotor_damping;

  explicit RigidLoopModel(const ClosedLinkModel& g);

  int nq() const { return tree.nq; }
  int nv() const { return tree.nv; }
  /// Motor inputs of the rigid loop: generalized forces on the tree coordinates (size nv).
  int nu() const { return tree.nv; }
  int nc() const { return 5 * static_cast<int>(loops.size()); }  ///< constraint rows
  /// Tree dof of graph joint j (-1 for a loop joint).
  int dof(int graph_joint) const {
    const int t = tree_joint[static_cast<std::size_t>(graph_joint)];
    return t > 0 ? tree.joints[t].idx_v : -1;
  }
};

}  // namespace flexdyn
