// Performance measures of closed-chain (parallel-driven) mechanisms, the RigidLoopModel overloads
// of analysis/manipulability.hpp (SPEC §1.2, seed ch. 3-4):
// the motors drive the actuated joints q_a; the passive ones follow the loop constraints.
//
//   velocity map        v = G q_a_dot,  G = dq/dq_a (nv x na, from J v = 0; assemble_velocity)
//   task Jacobian       x_dot = J_a q_a_dot,  J_a = J G  (J the tree's frame Jacobian)
//   actuator dynamics   M_a q_a_dd + h_a = u,  M_a = G^T M G,  h_a = G^T (h + M g_v),
//                       g_v = the tree accelerations at q_a_dd = 0 (assemble_acceleration)
//   dynamic ellipsoid   x_dd = J_a M_a^-1 u + b,  b = J g_v + J_dot v - J_a M_a^-1 h_a
// so the kinematic measures of manipulability.hpp apply to J_a and the dynamic ones to
// (J_a M_a^-1, b): the same definitions as for serial arms, with the motors' coordinates.
//
// Redundant mechanisms (more actuated joints than task rows): optimize_redundant_configuration
// moves along the self-motion (the null space of J_a) to the configuration that maximizes a
// measure while the frame stays where it is (gradient projection with a position correction; the
// gradient of kinematic measures by autodiff, manipulability_gradient; of the dynamic one
// by central differences through the loop assembly).
#pragma once
#include "flexdyn/closed_chain/constrained_dynamics.hpp"
#include "flexdyn/closed_chain/loop_closure.hpp"
#include "flexdyn/analysis/manipulability.hpp"

namespace flexdyn {

/// J_a = J G for a frame of the tree (RigidLoopModel::frame maps the graph's frames).
Eigen::MatrixXd task_jacobian(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q, int tree_frame,
                                       const Task& task = Task());

/// Dynamic manipulability with the actuator dynamics of the closed mechanism at (q, v) (assembled).
DynamicManipulability dynamic_manipulability(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                                      const Eigen::VectorXd& v, int tree_frame,
                                                      const Task& task = Task(), double rank_tol = 1e-10);

/// Gradient of a kinematic measure of J_a with respect to the actuated coordinates (size na), by
/// forward-mode autodiff along the self-consistent motion dq = G e_k: dJ_a = dJ G + J dG with
/// J_c,p dG_p = -dJ_c G (the constraints' derivative; dG's actuated rows are 0), then the
/// singular values' first-order perturbation.
Eigen::VectorXd manipulability_gradient(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                                 int tree_frame, ManipulabilityKind kind = ManipulabilityKind::Yoshikawa,
                                                 const Task& task = Task());

struct RedundancyOptions {
  ManipulabilityKind kind = ManipulabilityKind::Yoshikawa;
  bool dynamic = false;        ///< maximize the dynamic measure (at v = 0) instead of the kinematic one
  int max_iterations = 200;
  double tolerance = 1e-8;     ///< on the projected gradient's norm (measure units per rad)
  double initial_step = 0.1;   ///< rad along the self-motion
  double position_tolerance = 1e-10;  ///< m
};

struct RedundancyOptimum {
  Eigen::VectorXd q;           ///< assembled tree configuration at the optimum
  double measure = 0;
  double initial_measure = 0;
  int iterations = 0;
  double projected_gradient = 0;  ///< its norm at the end
  std::vector<double> history;    ///< the measure after each accepted step
};

/// Maximizes the measure over the self-motion of a redundant mechanism from the assembled q0,
/// keeping the frame's task coordinates (task rows of its position) fixed.
RedundancyOptimum optimize_redundant_configuration(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q0,
                                                   int tree_frame, const Task& task = Task(),
                                                   const RedundancyOptions& opt = RedundancyOptions());

}  // namespace flexdyn
