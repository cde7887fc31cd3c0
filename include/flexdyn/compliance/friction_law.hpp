// Friction laws of a rotating (or sliding) element (SPEC §2, seed 001 §2.2; issue 17), for the
// motor, gear and joint friction of drivetrains and robot joints. Every law is
//   tau = -g(|w|) sgn(w) - c w                                      (sliding, w != 0)
// with g the sliding level (N m, or N for a slider) and c the viscous coefficient:
//   Coulomb    g = F_c
//   Rubber     g = F {a1 |w| + a2 (-1 + e^(-lambda |w|)) + 1}       (seed 001 eq 2.7, the blade)
//   Stribeck   g = F_c + (F_s - F_c) e^(-(|w| / w_s)^delta)
//   LuGre      the Stribeck curve as its steady state, with a bristle state z (Canudas de Wit et
//              al. 1995):  z' = w - sigma0 |w| z / g(|w|),  tau = -(sigma0 z + sigma1 z' + c w)
// At w = 0 the static laws switch: an element at rest sticks while the torque it must transmit
// stays within the breakaway level g(0) (event-based stick/slip in the simulation layer), or the
// switch is regularised, sgn(w) -> tanh(w / epsilon) (regularised_friction_torque), which
// converges to the sliding law for |w| >> epsilon. The power the friction takes out, -tau w, is
// >= 0 for every law while sliding (for the Rubber law while its level stays >= 0: a1 >= 0,
// a2 <= 1). Templated on the scalar: the autodiff scalar gives exact slopes (linearisation).
#pragma once
#include <cmath>
#include <string>

#include "flexdyn/scalar/scalar_traits.hpp"

namespace flexdyn {

enum class FrictionKind { None, Coulomb, Rubber, Stribeck, LuGre };

struct FrictionLaw {
  FrictionKind kind = FrictionKind::None;
  double coulomb = 0;                ///< F_c (the Rubber law's F): the sliding level's scale
  double viscous = 0;                ///< c: viscous coefficient (per rad/s), any kind
  double breakaway_level = 0;        ///< F_s >= F_c (Stribeck, LuGre): the level at rest
  double stribeck_velocity = 1;      ///< w_s > 0 (Stribeck, LuGre)
  double stribeck_exponent = 2;      ///< delta > 0 (Stribeck, LuGre)
  double a1 = 0, a2 = 0, lambda = 0; ///< Rubber: eq 2.7's coefficients (a1 s/rad, a2 1, lambda s/rad)
  double sigma0 = 0, sigma1 = 0;     ///< LuGre: bristle stiffness (> 0) and damping (>= 0)

  static FrictionLaw none() { return FrictionLaw(); }
  static FrictionLaw coulomb_viscous(double F_c, double c = 0);
  static FrictionLaw rubber(double F, double a1, double a2, double lambda, double c = 0);
  static FrictionLaw stribeck(double F_c, double F_s, double w_s, double delta = 2, double c = 0);
  static FrictionLaw lugre(double F_c, double F_s, double w_s, double sigma0, double sigma1, double c = 0,
                           double delta = 2);

  /// ArgumentError naming `where` and the coefficient for a negative or non-finite coefficient,
  /// F_s < F_c, w_s <= 0, delta < 1 (an infinite slope at rest), sigma0 <= 0 or F_c <= 0 (LuGre,
  /// whose bristle rate divides by the level) or a Rubber level that goes negative.
  void check(const std::string& where) const;
  /// g(0): the largest torque the element holds at rest.
  double breakaway() const;
  bool has_state() const { return kind == FrictionKind::LuGre; }
  /// Does the law give any torque (a kind other than None, or a viscous part)?
  bool active() const { return kind != FrictionKind::None || viscous != 0; }
};

/// g(speed), speed >= 0: the sliding level (0 for None).
template <typename S>
S friction_level(const FrictionLaw& f, const S& speed) {
  using std::exp;
  using std::pow;
  switch (f.kind) {
    case FrictionKind::None:
      return S(0);
    case FrictionKind::Coulomb:
      return S(f.coulomb);
    case FrictionKind::Rubber:  // eq 2.7
      return S(f.coulomb) * (S(f.a1) * speed + S(f.a2) * (S(-1) + exp(S(-f.lambda) * speed)) + S(1));
    case FrictionKind::Stribeck:
    case FrictionKind::LuGre:
      return S(f.coulomb) +
             S(f.breakaway_level - f.coulomb) * exp(-pow(speed / S(f.stribeck_velocity), S(f.stribeck_exponent)));
  }
  return S(0);
}

namespace detail {
template <typename S>
S sign_of(const S& w) {
  const double x = value_of(w);
  return S(x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0));
}
template <typename S>
S magnitude(const S& w) {
  return value_of(w) < 0 ? S(-w) : w;
}
}  // namespace detail

/// The sliding torque -g(|w|) sgn(w) - c w (0 at w = 0 but for the viscous part: the switch is
/// the simulation's, or regularise it). LuGre: its steady-state (Stribeck) curve.
template <typename S>
S friction_torque(const FrictionLaw& f, const S& w) {
  return -friction_level(f, detail::magnitude(w)) * detail::sign_of(w) - S(f.viscous) * w;
}

/// -g(|w|) tanh(w / epsilon) - c w, epsilon > 0 (rad/s): smooth through w = 0.
template <typename S>
S regularised_friction_torque(const FrictionLaw& f, const S& w, double epsilon) {
  using std::exp;
  // tanh(w / epsilon) on any scalar, as s (1 - e) / (1 + e) with e = exp(-2 |w| / epsilon) <= 1: no
  // overflow, and a finite derivative however large |w| / epsilon (s = +1 at w = 0 keeps the slope 1 / epsilon)
  const S a = detail::magnitude(w);
  const S e = exp(S(-2) * a / S(epsilon));
  const S tanh_w = (value_of(w) < 0 ? S(-1) : S(1)) * (S(1) - e) / (S(1) + e);
  return -friction_level(f, a) * tanh_w - S(f.viscous) * w;
}

/// LuGre: the bristle state's rate z' = w - sigma0 |w| z / g(|w|).
template <typename S>
S lugre_bristle_rate(const FrictionLaw& f, const S& w, const S& z) {
  return w - S(f.sigma0) * detail::magnitude(w) * z / friction_level(f, detail::magnitude(w));
}

/// LuGre: the torque -(sigma0 z + sigma1 z' + c w) at the bristle state z.
template <typename S>
S lugre_torque(const FrictionLaw& f, const S& w, const S& z) {
  return -(S(f.sigma0) * z + S(f.sigma1) * lugre_bristle_rate(f, w, z) + S(f.viscous) * w);
}

}  // namespace flexdyn
