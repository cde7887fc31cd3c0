// Conversions between the small-deformation state (x, xd) and the exact model's augmented (q, v)
// of the same robot (SPEC §1.3-1.4): the same deformation coordinates, R_D = exp(delta).
#pragma once
#include "flexdyn/small_deformation/model.hpp"

namespace flexdyn {

/// The exact-formulation state (augmented q, v of `sm.compliant`) with the same deformation
/// coordinates: R_D = exp(delta) and the rate of delta as the rotation vector's rate.
void small_to_exact_state(const SmallDeformationModel& sm, const Eigen::VectorXd& x, const Eigen::VectorXd& xd,
                          Eigen::VectorXd& q, Eigen::VectorXd& v);
/// The inverse map: delta = log R_D (for direct/passive joints the swing part, q the twist angle).
/// If ddq (augmented accelerations) is given, xdd receives the matching state accelerations.
void exact_to_small_state(const SmallDeformationModel& sm, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                          Eigen::VectorXd& x, Eigen::VectorXd& xd, const Eigen::VectorXd* ddq = nullptr,
                          Eigen::VectorXd* xdd = nullptr);

}  // namespace flexdyn
