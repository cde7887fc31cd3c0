// The moment about a compliant joint's axis under backlash (SPEC §1.3, Fig 7.4;
// seed eqs 8.21-8.22), shared by the exact and the small-deformation
// formulations. delta_a is the axial deformation (gear twist), rate_a its rate.
//   dead_zone(x) = x - b (x > b), 0 (|x| <= b), x + b (x < -b)
//   Hertz:            elastic = sign k_h p^e, damping = lambda p^e rate_a, p = |delta_a| - b > 0,
//                     potential k_h p^(e+1) / (e + 1)
//   ContinuousTorque: elastic = k dz, damping = c rate_a, potential 1/2 k dz^2, except that the
//                     damping is clamped so elastic + damping never pulls (changes sign)
// Both laws exert nothing inside the clearance. The moment on the link is -(elastic + damping).
// (The seed's PiecewiseLinear law keeps the axial spring in the quadratic potential with the
// dead zone and the damper everywhere; see joint_spring.hpp and small_deformation_dynamics.hpp.)
#pragma once
#include <cmath>

#include "flexdyn/compliance/joint_compliance.hpp"
#include "flexdyn/scalar/scalar_traits.hpp"

namespace flexdyn {

namespace detail {

/// Signed excess of x beyond the dead zone [-b, b].
template <typename S>
inline S dead_zone(const S& x, double b) {
  if (b == 0.0) return x;  // no clearance: keep derivatives at x = 0
  if (value_of(x) > b) return x - S(b);
  if (value_of(x) < -b) return x + S(b);
  return S(0);
}

}  // namespace detail

template <typename S>
struct AxialContact {
  S elastic = S(0);    ///< dV/d delta_a
  S damping = S(0);    ///< dissipative part of the axial moment
  S potential = S(0);  ///< energy stored in the contact
};

/// Axial contact of the Hertz and ContinuousTorque laws; k and c are the axial stiffness and
/// damping (a^T K_r a, a^T B_r a) used by ContinuousTorque.
template <typename S>
AxialContact<S> axial_contact(const CompliantJointParams& par, const S& delta_a, const S& rate_a, double k, double c) {
  using std::pow;
  AxialContact<S> r;
  const S excess = detail::dead_zone<S>(delta_a, par.backlash);
  if (!(value_of(excess) != 0.0 || (par.backlash == 0.0 && value_of(delta_a) == 0.0))) return r;
  const double sgn = value_of(excess) > 0 ? 1.0 : -1.0;
  if (par.backlash_law == BacklashLaw::Hertz) {
    const S pen = sgn * excess;  // > 0
    const S pe = pow(pen, S(par.hertz_exponent));
    r.elastic = sgn * S(par.hertz_stiffness) * pe;
    r.damping = S(par.hunt_crossley) * pe * rate_a;
    r.potential = S(par.hertz_stiffness) * pe * pen / S(par.hertz_exponent + 1.0);
  } else {  // ContinuousTorque: spring + damper, but never pulling
    r.elastic = S(k) * excess;
    r.damping = S(c) * rate_a;
    r.potential = S(0.5 * k) * excess * excess;
    if (value_of(r.elastic + r.damping) * sgn < 0) r.damping = -r.elastic;
  }
  return r;
}

}  // namespace flexdyn
