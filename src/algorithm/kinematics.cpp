// Explicit instantiation of the double kinematics and Jacobians.
#define FLEXDYN_INSTANTIATING
#include "flexdyn/algorithm/jacobian.hpp"
