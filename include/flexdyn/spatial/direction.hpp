// Unit vectors from user-given directions (joint axes), safe at any magnitude.
#pragma once
#include <algorithm>
#include <cmath>

#include "flexdyn/scalar/scalar_traits.hpp"
#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

/// The unit vector along `a`, or false when `a` is zero or has a non-finite entry. The vector is
/// divided by its largest component before it is normalised, so a finite axis of any magnitude
/// (xyz="0 -1e200 0", "1e-300 0 0") keeps its direction instead of overflowing to (0, 0, 0).
template <typename S>
bool unit_direction(const Vector3<S>& a, Vector3<S>& unit) {
  double largest = 0;
  for (int k = 0; k < 3; ++k) {
    const double x = value_of(a[k]);
    if (!std::isfinite(x)) return false;
    largest = std::max(largest, std::abs(x));
  }
  if (!(largest > 0)) return false;
  const Vector3<S> b = a / S(largest);
  unit = b / b.norm();
  return true;
}

}  // namespace flexdyn
