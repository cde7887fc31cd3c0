// Closed kinematic chains in URDF. URDF describes a tree; the links and joints of
// the tree are read as usual (every moving joint revolute or continuous, each with a
// <flexdyn:compliance> element giving its drive and springs, io/compliant_urdf.hpp),
// and the joints that close loops are extension elements under <robot>, ignored by
// other URDF tools:
//
//   <flexdyn:loop_joint name="joint6" type="revolute">
//     <parent link="link4"/>                      <!-- the ir side (nearer the base) -->
//     <child link="link5"/>                       <!-- the it side -->
//     <origin xyz="0 0 0.5" rpy="0 0 0"/>         <!-- joint frame in the parent link's frame -->
//     <child_origin xyz="0 0 0" rpy="0 0 0"/>     <!-- joint frame in the child link's frame -->
//     <axis xyz="0 1 0"/>                         <!-- joint frame; default 0 0 1 -->
//     <flexdyn:compliance> ... </flexdyn:compliance>
//   </flexdyn:loop_joint>
//
// and named points on links (end-effectors, tool frames):
//
//   <flexdyn:frame name="end_effector" link="link5"><origin xyz="0.7 0 0"/></flexdyn:frame>
//
// Loop joints are revolute (their drive may be passive, gear or direct; an actuated
// joint must stay in the spanning tree, closed_chain/rigid_loop_model.hpp). Errors name the
// file, line and joint or link.
#pragma once
#include <string>

#include "flexdyn/closed_chain/closed_link_model.hpp"

namespace flexdyn {

ClosedLinkModel load_closed_link_urdf(const std::string& path);
ClosedLinkModel load_closed_link_urdf_string(const std::string& xml, const std::string& source_name = "<string>");

}  // namespace flexdyn
