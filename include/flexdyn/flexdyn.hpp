// flexdyn: dynamics of robots with compliant joints. Umbrella header: every public header, by
// folder of the house (docs/README of each folder: docs/<folder>.md).
#pragma once
#include "flexdyn/config.hpp"
#include "flexdyn/exception.hpp"
// scalars and spatial algebra
#include "flexdyn/scalar/counted.hpp"
#include "flexdyn/scalar/dual.hpp"
#include "flexdyn/spatial/types.hpp"
#include "flexdyn/spatial/motion.hpp"
#include "flexdyn/spatial/se3.hpp"
#include "flexdyn/spatial/so3.hpp"
#include "flexdyn/spatial/inertia.hpp"
// the rigid tree: model and algorithms
#include "flexdyn/model/joint.hpp"
#include "flexdyn/model/frame.hpp"
#include "flexdyn/model/model.hpp"
#include "flexdyn/model/data.hpp"
#include "flexdyn/model/configuration.hpp"
#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/algorithm/jacobian.hpp"
#include "flexdyn/algorithm/rnea.hpp"
#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/aba.hpp"
#include "flexdyn/algorithm/derivatives.hpp"
// joint laws
#include "flexdyn/compliance/joint_compliance.hpp"
#include "flexdyn/compliance/backlash_law.hpp"
#include "flexdyn/compliance/joint_spring.hpp"
// the exact compliant formulation
#include "flexdyn/compliant/model.hpp"
#include "flexdyn/compliant/data.hpp"
#include "flexdyn/compliant/dynamics.hpp"
#include "flexdyn/compliant/joint_twist.hpp"
#include "flexdyn/compliant/static_deflection.hpp"
#include "flexdyn/compliant/end_effector_error.hpp"
// the seed's small-deformation formulation
#include "flexdyn/small_deformation/model.hpp"
#include "flexdyn/small_deformation/data.hpp"
#include "flexdyn/small_deformation/dynamics.hpp"
#include "flexdyn/small_deformation/static_deflection.hpp"
#include "flexdyn/small_deformation/state_conversion.hpp"
// closed chains: compliant closed links, rigid loops
#include "flexdyn/closed_chain/closed_link_model.hpp"
#include "flexdyn/closed_chain/closed_link_data.hpp"
#include "flexdyn/closed_chain/closed_link_dynamics.hpp"
#include "flexdyn/closed_chain/rigid_loop_model.hpp"
#include "flexdyn/closed_chain/rigid_loop_data.hpp"
#include "flexdyn/closed_chain/loop_closure.hpp"
#include "flexdyn/closed_chain/constrained_dynamics.hpp"
// simulation
#include "flexdyn/simulation/options.hpp"
#include "flexdyn/simulation/result.hpp"
#include "flexdyn/simulation/trajectory.hpp"
#include "flexdyn/simulation/controller.hpp"
#include "flexdyn/simulation/simulate.hpp"
// analysis
#include "flexdyn/analysis/manipulability.hpp"
#include "flexdyn/analysis/closed_chain_manipulability.hpp"
// io
#include "flexdyn/io/urdf.hpp"
#include "flexdyn/io/compliant_urdf.hpp"
#include "flexdyn/io/closed_link_urdf.hpp"
