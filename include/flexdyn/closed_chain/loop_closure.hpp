// Rigid closed loops (SPEC §1.5): constraint evaluation, assembly (position,
// velocity and acceleration levels), velocity maps, and projection onto the
// constraint manifold (the dynamics: closed_chain/constrained_dynamics.hpp). The mechanism is a RigidLoopModel: tree coordinates q, v
// and constraints phi(q) = 0, J(q) v = 0, J a + J_dot v = 0.
//
// Redundant constraints (planar loops written in 3-D) make J rank-deficient. Every
// solve below goes through the rank-revealing decomposition of J or of
// J M^-1 J^T with a relative threshold `rank_tolerance`, so redundant rows are
// dropped consistently and the multipliers are the minimum-norm ones.
#pragma once
#include <vector>

#include "flexdyn/closed_chain/closed_link_data.hpp"
#include "flexdyn/closed_chain/rigid_loop_data.hpp"
#include "flexdyn/closed_chain/rigid_loop_model.hpp"
#include "flexdyn/exception.hpp"

namespace flexdyn {



/// phi(q) (nc rows, 5 per loop); with `J` also the constraint Jacobian dphi/dq.
Eigen::VectorXd loop_residual(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                              Eigen::MatrixXd* J = nullptr);
/// The constraint Jacobian J(q) (nc x nv).
const Eigen::MatrixXd& loop_jacobian(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q);
/// J_dot(q, v) v, the acceleration-level bias: J a = -J_dot v on the constraint manifold.
Eigen::VectorXd loop_bias_acceleration(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& v);

/// d/de J(q + e dq) at e = 0: the constraint Jacobian's derivative along dq (nc x nv; Dual).
Eigen::MatrixXd loop_jacobian_derivative(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                         const Eigen::VectorXd& dq);

struct AssemblyResult {
  Eigen::VectorXd q;
  int iterations = 0;
  double residual = 0;  ///< max |phi| at q
};

/// Position-level assembly: solves phi(q) = 0 for the passive coordinates with the actuated
/// ones held at q_guess's values (Levenberg-Marquardt from q_guess, which selects the branch).
/// Throws LoopClosureError naming the loop with the largest residual when it cannot close.
AssemblyResult assemble(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q_guess,
                        const LoopOptions& opt = LoopOptions());
/// Velocity level: v with v[actuated] = v_actuated and J v = 0.
Eigen::VectorXd assemble_velocity(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                  const Eigen::VectorXd& v_actuated, const LoopOptions& opt = LoopOptions());
/// The velocity map G = dq/dq_a at an assembled q (nv x na): v = G v_actuated for every
/// v_actuated, from one factorisation of the passive columns. Throws LoopClosureError at a
/// singular configuration.
Eigen::MatrixXd loop_velocity_map(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                  const LoopOptions& opt = LoopOptions());
/// Derivatives of the velocity map along the loop-consistent motions of the motors: dG[k] =
/// d G / d s along dq = G e_k, from the differentiated constraints J_p dG_p = -(dJ . dq) G (the
/// actuated rows are 0); one factorisation for all k.
std::vector<Eigen::MatrixXd> loop_velocity_map_derivatives(const RigidLoopModel& m, RigidLoopData& d,
                                                           const Eigen::VectorXd& q, const Eigen::MatrixXd& G,
                                                           const LoopOptions& opt = LoopOptions());
/// Acceleration level: a with a[actuated] = a_actuated and J a = -J_dot v.
Eigen::VectorXd assemble_acceleration(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                      const Eigen::VectorXd& v, const Eigen::VectorXd& a_actuated,
                                      const LoopOptions& opt = LoopOptions());

/// Projection onto the constraint manifold in the kinetic-energy metric: q moves by
/// -M^-1 J^T (J M^-1 J^T)^+ phi until |phi| <= tol, then v by -M^-1 J^T (J M^-1 J^T)^+ J v.
/// Returns the number of position iterations; throws LoopClosureError if it cannot converge.
int project_to_constraints(const RigidLoopModel& m, RigidLoopData& d, Eigen::VectorXd& q, Eigen::VectorXd& v,
                           const LoopOptions& opt = LoopOptions());

/// Kinetic plus gravitational potential energy of the rigid mechanism (J).
double loop_energy(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q, const Eigen::VectorXd& v);

/// Tree configuration -> state of the compliant closed-link model with every joint undeformed
/// (rotor angles N q). v gives the link velocities (zero deformation rate).
ClosedLinkState undeformed_closed_link_state(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& v);

}  // namespace flexdyn
