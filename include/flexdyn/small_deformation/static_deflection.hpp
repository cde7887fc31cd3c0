// Static deflection of the small-deformation model (SPEC §1.3, seed Fig 7.6): under gravity, with
// the motor-side angles held at q_rigid (gear-driven joints: the rotor; direct drive: the motor
// holds the joint angle; passive joints hang free), the deformations where the springs balance
// gravity. Newton's method on the state accelerations with an autodiff Jacobian, the solver the
// exact model uses (compliant/static_deflection.hpp); options and result are the same types
// (result.q is the state x). Inside a backlash gap the axial stiffness is zero: the Jacobian is
// taken on the same arm without clearances (a semi-smooth Newton step), starting on the loaded
// side of every gap. No external wrench (options.frame must be -1).
#pragma once
#include "flexdyn/compliant/static_deflection.hpp"
#include "flexdyn/small_deformation/model.hpp"

namespace flexdyn {

/// Throws ConvergenceError naming the joint if Newton's method does not converge.
StaticDeflectionResult static_deflection(const SmallDeformationModel& sm, const Eigen::VectorXd& q_rigid,
                                         const StaticDeflectionOptions& options = StaticDeflectionOptions());

}  // namespace flexdyn
