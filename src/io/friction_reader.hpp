// Internal: a FrictionLaw from named numbers (F, c, a1, a2, lambda, Fs, ws, delta, sigma0, sigma1;
// compliance/friction_law.hpp), shared by the drivetrain file format and the URDF extension. The
// reader gives need(key) (the number, or fails naming the key), get(key, fallback), has(key) and
// fail(message). Not installed.
#pragma once
#include <string>

#include "flexdyn/compliance/friction_law.hpp"

namespace flexdyn {
namespace detail {

/// `law` empty: viscous only (c), and a law's own keys are refused.
template <typename Reader>
FrictionLaw read_friction_law(const std::string& law, const Reader& r) {
  const double c = r.get("c", 0);
  if (law.empty()) {
    for (const char* k : {"F", "a1", "a2", "lambda", "Fs", "ws", "delta", "sigma0", "sigma1"})
      if (r.has(k)) r.fail(std::string("key '") + k + "' needs a friction law");
    FrictionLaw f;
    f.viscous = c;
    return f;
  }
  if (law == "coulomb") return FrictionLaw::coulomb_viscous(r.need("F"), c);
  if (law == "rubber") return FrictionLaw::rubber(r.need("F"), r.need("a1"), r.need("a2"), r.need("lambda"), c);
  if (law == "stribeck") return FrictionLaw::stribeck(r.need("F"), r.need("Fs"), r.need("ws"), r.get("delta", 2), c);
  if (law == "lugre")
    return FrictionLaw::lugre(r.need("F"), r.need("Fs"), r.need("ws"), r.need("sigma0"), r.get("sigma1", 0), c,
                              r.get("delta", 2));
  r.fail("unknown friction law '" + law + "' (known: coulomb, rubber, stribeck, lugre)");
  return FrictionLaw();
}

}  // namespace detail
}  // namespace flexdyn
