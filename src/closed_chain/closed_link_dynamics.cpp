// The double instantiation of the compliant closed-link dynamics (seed ch. 9).
#define FLEXDYN_INSTANTIATING
#include "flexdyn/closed_chain/closed_link_dynamics.hpp"
