// Dynamics of rigid closed loops (SPEC §1.5) on the tree coordinates of a RigidLoopModel.
// Redundant constraints (planar loops written in 3-D) make J rank-deficient: the solves go through
// the rank-revealing decomposition of J M^-1 J^T with a relative threshold (LoopOptions::rank_tolerance),
// so redundant rows are dropped consistently and the multipliers are the minimum-norm ones.
#pragma once
#include "flexdyn/closed_chain/loop_closure.hpp"
#include "flexdyn/closed_chain/rigid_loop_data.hpp"

namespace flexdyn {

/// Forward dynamics of the closed mechanism: M a + h + D v = tau + J^T lambda, J a = -J_dot v
/// - 2 alpha J v - beta^2 phi (Baumgarte terms of opt, zero by default), with the rotors' reflected
/// inertia in M (m.tree.armature) and their damping D = diag(m.rotor_damping). Results in d.ddq
/// (returned), d.lambda and d.rank.
const Eigen::VectorXd& constrained_forward_dynamics(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                                    const Eigen::VectorXd& v, const Eigen::VectorXd& tau,
                                                    const LoopOptions& opt = LoopOptions());

/// Inverse dynamics of a parallel mechanism: the actuated joints follow (q_a, v_a, a_a); the
/// passive ones are assembled (from q_guess's branch) and the actuator torques balance the tree's
/// inverse dynamics (rotors included: armature and rotor_damping) with the constraint forces:
/// tau_tree = S^T u + J^T lambda. Results in d.u
/// (returned, one per actuated joint), d.q, d.v, d.ddq (the assembled motion) and d.lambda.
const Eigen::VectorXd& loop_inverse_dynamics(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q_guess,
                                             const Eigen::VectorXd& q_a, const Eigen::VectorXd& v_a,
                                             const Eigen::VectorXd& a_a, const LoopOptions& opt = LoopOptions());

}  // namespace flexdyn
