// Linearisation of a model's first-order dynamics about an operating point (issue 17): with the
// state y = (q, v) and the inputs u,
//   y' = f(y, u),   f = (v, a(q, v, u))      (a: the model's forward dynamics)
// the Jacobians A = df/dy and B = df/du, exact through the autodiff scalar (one forward-mode
// sweep per column), and the output map of the whole state: C = I, D = 0 (pick rows of C for the
// outputs a sensor gives). For the rigid robot (aba, u = tau) the configuration must be a vector
// space: revolute and prismatic joints only (a free flyer's or an unbounded joint's coordinates
// are not; ArgumentError naming the joint). The small-deformation model's state (x, xd) is one
// (u: the motor inputs); the exact compliant model's configuration is a manifold, so it is
// linearised in its tangent space (below). Sizes are checked (ArgumentError naming the argument).
#pragma once
#include <Eigen/Dense>

#include "flexdyn/drivetrain/model.hpp"
#include "flexdyn/model/model.hpp"
#include "flexdyn/small_deformation/model.hpp"

namespace flexdyn {

struct LinearSystem {
  Eigen::MatrixXd A, B, C, D;  ///< y' = A y + B u, output = C y + D u (deviations from the point)
};

/// The rigid robot: y = (q, v), u = tau (size nv).
LinearSystem linearize(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& tau);
/// The exact compliant model (compliant/model.hpp): about the configuration q (size nq, unit
/// quaternions) and velocity v, in the tangent space of the configuration manifold,
/// y = (xi, v) with q = integrate(q0, xi) (size 2 nv), u the motor inputs (size nu). Its
/// kinematic block is xi' = Jr(xi)^-1 v (SE(3) for the links' free flyers), the dynamics block
/// exact through the autodiff scalar, friction included (regularised). Planar joints: ArgumentError.
LinearSystem linearize(const CompliantModel& cm, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                       const Eigen::VectorXd& u);
/// The small-deformation model: y = (x, xd), u the motor inputs (size n).
LinearSystem linearize(const SmallDeformationModel& sm, const Eigen::VectorXd& x, const Eigen::VectorXd& xd,
                       const Eigen::VectorXd& u);
/// A drivetrain (drivetrain/dynamics.hpp): y = the state without its five energy accounts (angles,
/// rates, inductive currents, LuGre bristles; size nx - 5; x may also be the whole state), u its
/// inputs. Static friction laws: regularised with friction_epsilon > 0 (rad/s), else the sliding
/// law with the sign of each rate (at w = 0 only its viscous part: a stuck element's Coulomb
/// torque has no slope).
LinearSystem linearize(const DrivetrainModel& m, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                       double friction_epsilon = 0);

}  // namespace flexdyn
