// The double instantiation of the small-deformation dynamics (small_deformation/dynamics.hpp).
#define FLEXDYN_INSTANTIATING
#include "flexdyn/small_deformation/dynamics.hpp"
