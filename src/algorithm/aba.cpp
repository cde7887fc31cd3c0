// Explicit instantiation of the double ABA.
#define FLEXDYN_INSTANTIATING
#include "flexdyn/algorithm/aba.hpp"
