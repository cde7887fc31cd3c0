// The magnitudes a model accepts: masses, rotational inertias and lengths that double
// precision can carry through the algorithms (products like m l^2, reciprocals of articulated
// inertias) without overflow or underflow. Far wider than any robot; a value outside is a typo
// or a fuzzed file, refused with a ModelError naming it, instead of an inf or NaN later.
#pragma once
#include <cmath>
#include <sstream>
#include <string>

#include "flexdyn/exception.hpp"

namespace flexdyn {

/// Positive masses (kg) and rotational-inertia scales (kg m^2) below this are refused (zero is
/// allowed: a massless link): the algorithms' reciprocals of them overflow.
constexpr double kMinPositiveInertia = 1e-30;
constexpr double kMaxMass = 1e15;      ///< kg (the heaviest machines are ~1e7 kg)
constexpr double kMaxInertia = 1e21;   ///< kg m^2, any entry
constexpr double kMaxLength = 1e6;     ///< m, any coordinate of a placement or centre of mass
constexpr double kMaxStiffness = 1e20; ///< any stiffness or damping entry (SI units)
constexpr double kMaxGearRatio = 1e9;
constexpr double kMinGearRatio = 1e-9;  ///< the reciprocal of kMaxGearRatio
constexpr double kMaxMotorConstant = 1e15;  ///< N m per unit of command (the largest motors give ~1e5)

namespace detail {

/// ModelError "<where>: <what> <value> <unit> is <outside the bound>" when |x| > bound.
inline void check_at_most(double x, double bound, const std::string& where, const char* what, const char* unit) {
  if (!(std::abs(x) <= bound)) {
    std::ostringstream os;
    const std::string u = *unit ? std::string(" ") + unit : std::string();
    os << where << ": " << what << " " << x << u << " exceeds " << bound << u << " in magnitude (the algorithms' products of it overflow double precision)";
    throw ModelError(os.str());
  }
}

/// ModelError "<where>: <what> <value> <unit> is below <bound>" when x < bound (x > 0 checked before).
inline void check_at_least(double x, double bound, const std::string& where, const char* what, const char* unit) {
  if (!(x >= bound)) {
    std::ostringstream os;
    const std::string u = *unit ? std::string(" ") + unit : std::string();
    os << where << ": " << what << " " << x << u << " is below " << bound << u << " (the algorithms' reciprocals of it overflow double precision)";
    throw ModelError(os.str());
  }
}

}  // namespace detail
}  // namespace flexdyn
