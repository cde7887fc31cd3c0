// What the algorithms need to know about a scalar type beyond Eigen's NumTraits:
// its plain double value (for branching and checks). Overloads for the
// counting and autodiff scalars live next to those types.
#pragma once
#include <cmath>

namespace flexdyn {

inline double value_of(double x) { return x; }

}  // namespace flexdyn
