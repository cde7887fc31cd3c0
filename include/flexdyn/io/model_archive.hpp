// Model archives: every field of a model as versioned text, exact to the last bit (doubles with 17
// significant digits), so that a model travels to another process or machine and comes back
// equal. Python's pickle uses them (flexdyn.Model and the other models pickle, docs/sweeps.md),
// which is how flexdyn.sweep sends models to its process pool and to Dask workers.
//
// A rigid Model is written field by field (joints, placements, bodies, frames, limits, gravity,
// warnings) and rebuilt with add_joint, so its indices and name lookups are those of the original.
// The derived models are written as what they are built from: a CompliantModel as its rigid Model
// and per-joint CompliantJointParams, a SmallDeformationModel as its CompliantModel, a
// RigidLoopModel as its ClosedLinkModel (links, joints with their placements and parameters,
// frames), and rebuilt by their constructors, so the rebuilt model passes the same checks.
//
// Reading refuses, with an ArgumentError naming the archive and the field, a text of another kind
// or version, a truncated text or a malformed number.
#pragma once
#include <string>

#include "flexdyn/calibration/dh_compliance.hpp"
#include "flexdyn/calibration/dh_robot.hpp"
#include "flexdyn/closed_chain/closed_link_model.hpp"
#include "flexdyn/closed_chain/rigid_loop_model.hpp"
#include "flexdyn/compliant/model.hpp"
#include "flexdyn/model/model.hpp"
#include "flexdyn/small_deformation/model.hpp"

namespace flexdyn {

std::string to_archive(const Model& model);
std::string to_archive(const CompliantModel& model);
std::string to_archive(const SmallDeformationModel& model);
std::string to_archive(const ClosedLinkModel& model);
std::string to_archive(const RigidLoopModel& model);
std::string to_archive(const DhRobot& robot);
std::string to_archive(const DhCompliance& compliance);

Model model_from_archive(const std::string& text);
CompliantModel compliant_model_from_archive(const std::string& text);
SmallDeformationModel small_deformation_model_from_archive(const std::string& text);
ClosedLinkModel closed_link_model_from_archive(const std::string& text);
RigidLoopModel rigid_loop_model_from_archive(const std::string& text);
DhRobot dh_robot_from_archive(const std::string& text);
DhCompliance dh_compliance_from_archive(const std::string& text);

}  // namespace flexdyn
