// Loading robots from URDF (urdfdom). Joint order, frames and the
// configuration layout follow Pinocchio's URDF parser, so results compare
// one-to-one:
//  - joints in depth-first order of the link tree (children in urdfdom's order);
//  - "fixed" joints are not joints: the child link is merged into its parent
//    body and a fixed_joint frame and a body frame are added;
//  - "continuous" joints are revolute_unbounded (q = [cos, sin]);
//  - floating_base = true adds a free-flyer joint "root_joint" under the root link.
// Every failure raises UrdfError naming the file and, where there is one, the
// link or joint and its line in the file.
#pragma once
#include <string>

#include "flexdyn/model/model.hpp"

namespace flexdyn {

/// Loads the URDF file at `path`.
Model load_urdf(const std::string& path, bool floating_base = false);

/// The text of a URDF file; UrdfError naming the path when it cannot be read.
std::string read_urdf_file(const std::string& path);

/// Loads a URDF from its XML text; `source_name` is used in error messages.
Model load_urdf_string(const std::string& xml, bool floating_base = false,
                       const std::string& source_name = "<string>");

}  // namespace flexdyn
