// Rigid closed loops (SPEC §1.5): constraint evaluation, assembly (position,
// velocity and acceleration levels), constrained forward dynamics with redundant
// constraints, inverse dynamics of parallel mechanisms, and projection onto the
// constraint manifold. The mechanism is a RigidLoopModel: tree coordinates q, v
// and constraints phi(q) = 0, J(q) v = 0, J a + J_dot v = 0.
//
// Redundant constraints (planar loops written in 3-D) make J rank-deficient. Every
// solve below goes through the rank-revealing decomposition of J or of
// J M^-1 J^T with a relative threshold `rank_tolerance`, so redundant rows are
// dropped consistently and the multipliers are the minimum-norm ones.
#pragma once
#include "flexdyn/closed_chain/closed_link_dynamics.hpp"
#include "flexdyn/algorithm/jacobian.hpp"
#include "flexdyn/exception.hpp"
#include "flexdyn/model/data.hpp"
#include "flexdyn/closed_chain/rigid_loop_model.hpp"

namespace flexdyn {

/// A loop cannot close (no configuration satisfies the constraints for the given active joints),
/// or a solve met a singular configuration. The message names the loop or the joints.
class LoopClosureError : public Error {
 public:
  using Error::Error;
};

struct LoopOptions {
  double tolerance = 1e-12;      ///< on max |phi| (m and rad)
  int max_iterations = 100;
  double rank_tolerance = 1e-9;  ///< relative singular-value threshold
};

/// Work space of the loop algorithms (one per thread).
struct LoopData {
  Data tree;
  DataTpl<Dual> tree_dual;
  Eigen::MatrixXd J;        ///< nc x nv constraint Jacobian (last evaluated)
  Eigen::MatrixXd Jframe;   ///< 6 x nv
  explicit LoopData(const RigidLoopModel& m)
      : tree(m.tree), tree_dual(m.tree_dual), J(m.nc(), m.nv()), Jframe(6, m.nv()) {}
};

/// phi(q) (nc rows, 5 per loop); with `J` also the constraint Jacobian dphi/dq.
Eigen::VectorXd loop_residual(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q,
                              Eigen::MatrixXd* J = nullptr);
/// The constraint Jacobian J(q) (nc x nv).
const Eigen::MatrixXd& loop_jacobian(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q);
/// J_dot(q, v) v, the acceleration-level bias: J a = -J_dot v on the constraint manifold.
Eigen::VectorXd loop_bias_acceleration(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& v);

/// d/de J(q + e dq) at e = 0: the constraint Jacobian's derivative along dq (nc x nv; Dual).
Eigen::MatrixXd loop_jacobian_derivative(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q,
                                         const Eigen::VectorXd& dq);

struct AssemblyResult {
  Eigen::VectorXd q;
  int iterations = 0;
  double residual = 0;  ///< max |phi| at q
};

/// Position-level assembly: solves phi(q) = 0 for the passive coordinates with the actuated
/// ones held at q_guess's values (Levenberg-Marquardt from q_guess, which selects the branch).
/// Throws LoopClosureError naming the loop with the largest residual when it cannot close.
AssemblyResult assemble(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q_guess,
                        const LoopOptions& opt = LoopOptions());
/// Velocity level: v with v[actuated] = v_actuated and J v = 0.
Eigen::VectorXd assemble_velocity(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q,
                                  const Eigen::VectorXd& v_actuated, const LoopOptions& opt = LoopOptions());
/// The velocity map G = dq/dq_a at an assembled q (nv x na): v = G v_actuated for every
/// v_actuated, from one factorisation of the passive columns. Throws LoopClosureError at a
/// singular configuration.
Eigen::MatrixXd loop_velocity_map(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q,
                                  const LoopOptions& opt = LoopOptions());
/// Derivatives of the velocity map along the loop-consistent motions of the motors: dG[k] =
/// d G / d s along dq = G e_k, from the differentiated constraints J_p dG_p = -(dJ . dq) G (the
/// actuated rows are 0); one factorisation for all k.
std::vector<Eigen::MatrixXd> loop_velocity_map_derivatives(const RigidLoopModel& m, LoopData& d,
                                                           const Eigen::VectorXd& q, const Eigen::MatrixXd& G,
                                                           const LoopOptions& opt = LoopOptions());
/// Acceleration level: a with a[actuated] = a_actuated and J a = -J_dot v.
Eigen::VectorXd assemble_acceleration(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q,
                                      const Eigen::VectorXd& v, const Eigen::VectorXd& a_actuated,
                                      const LoopOptions& opt = LoopOptions());

struct ConstrainedDynamics {
  Eigen::VectorXd a;       ///< tree accelerations
  Eigen::VectorXd lambda;  ///< constraint forces (nc; minimum norm where rows are redundant)
  int rank = 0;            ///< rank of the constraint Jacobian
};

/// Forward dynamics of the closed mechanism: M a + h = tau + J^T lambda, J a = -J_dot v
/// - 2 alpha J v - beta^2 phi (Baumgarte terms, zero by default; use projection instead).
ConstrainedDynamics constrained_forward_dynamics(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q,
                                                 const Eigen::VectorXd& v, const Eigen::VectorXd& tau,
                                                 double baumgarte_alpha = 0, double baumgarte_beta = 0,
                                                 const LoopOptions& opt = LoopOptions());

struct ParallelInverseDynamics {
  Eigen::VectorXd q, v, a;  ///< the assembled tree motion
  Eigen::VectorXd u;        ///< actuator torques (one per actuated joint, graph order)
  Eigen::VectorXd lambda;   ///< constraint forces
};

/// Inverse dynamics of a parallel mechanism: the actuated joints follow (q_a, v_a, a_a); the
/// passive ones are assembled (from q_guess's branch) and the actuator torques balance the tree's
/// inverse dynamics with the constraint forces: tau_tree = S^T u + J^T lambda.
ParallelInverseDynamics parallel_inverse_dynamics(const RigidLoopModel& m, LoopData& d,
                                                  const Eigen::VectorXd& q_guess, const Eigen::VectorXd& q_a,
                                                  const Eigen::VectorXd& v_a, const Eigen::VectorXd& a_a,
                                                  const LoopOptions& opt = LoopOptions());

/// Projection onto the constraint manifold in the kinetic-energy metric: q moves by
/// -M^-1 J^T (J M^-1 J^T)^+ phi until |phi| <= tol, then v by -M^-1 J^T (J M^-1 J^T)^+ J v.
/// Returns the number of position iterations; throws LoopClosureError if it cannot converge.
int project_to_constraints(const RigidLoopModel& m, LoopData& d, Eigen::VectorXd& q, Eigen::VectorXd& v,
                           const LoopOptions& opt = LoopOptions());

/// Kinetic plus gravitational potential energy of the rigid mechanism (J).
double loop_energy(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q, const Eigen::VectorXd& v);

/// Tree configuration -> state of the compliant closed-link model with every joint undeformed
/// (rotor angles N q). v gives the link velocities (zero deformation rate).
ClosedLinkState undeformed_closed_link_state(const RigidLoopModel& m, LoopData& d, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& v);

}  // namespace flexdyn
