// Explicit instantiation of the double RNEA, nonlinear effects and gravity.
#define FLEXDYN_INSTANTIATING
#include "flexdyn/algorithm/rnea.hpp"
