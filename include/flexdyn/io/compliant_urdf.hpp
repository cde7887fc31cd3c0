// Compliance, backlash and actuator parameters in URDF: an extension element
// inside <joint>, ignored by other URDF tools:
//
//   <robot name="arm" xmlns:flexdyn="https://github.com/flexdyn/urdf">
//     <joint name="joint1" type="revolute"> ...
//       <flexdyn:compliance>
//         <translational stiffness="1.65e7" damping="3.09e4"/>   <!-- N/m, N s/m -->
//         <rotational stiffness="4.0e6" damping="5.5e3"/>         <!-- N m/rad, N m s/rad -->
//         <backlash gap="5e-5" law="piecewise_linear"/>           <!-- rad; or hertz, continuous_torque -->
//         <actuator drive="gear" gear_ratio="60" rotor_inertia="1e-2"
//                   rotor_damping="1e-4" motor_constant="3e-2"/>
//         <friction on="rotor" law="coulomb" F="0.02" c="1e-4"/>    <!-- N m, N m s/rad -->
//         <friction on="joint" law="stribeck" F="1.5" Fs="2" ws="0.05" epsilon="1e-3"/>
//         <controller kp="79.6" kv="45.5"/>
//       </flexdyn:compliance>
//     </joint>
//
// Matrix-valued attributes (stiffness, damping, rotor_inertia) take 1 number
// (isotropic), 3 (diagonal) or 9 (full, row-major, symmetric), in the joint frame.
// Hertz backlash: hertz_stiffness, hertz_exponent (default 1.5), hunt_crossley.
// Friction (compliance/friction_law.hpp; on="rotor": gear drive only; on="joint": the bearing):
// law = coulomb (F, c), rubber (F, a1, a2, lambda, c) or stribeck (F, Fs, ws, delta = 2, c);
// without law, c alone is viscous; epsilon (rad/s) is the regularisation's speed scale.
// Joints without the element stay rigid. Errors name the file, line and joint.
#pragma once
#include <string>

#include "flexdyn/compliant/model.hpp"

namespace flexdyn {

CompliantModel load_compliant_urdf(const std::string& path, bool floating_base = false);

CompliantModel load_compliant_urdf_string(const std::string& xml, bool floating_base = false,
                                          const std::string& source_name = "<string>");

}  // namespace flexdyn
