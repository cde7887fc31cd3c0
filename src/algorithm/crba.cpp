// Explicit instantiation of the double CRBA.
#define FLEXDYN_INSTANTIATING
#include "flexdyn/algorithm/crba.hpp"
