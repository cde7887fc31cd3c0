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
  // one key at a time, in order (a call's arguments have no order): the first missing one is named
  if (law == "coulomb") return FrictionLaw::coulomb_viscous(r.need("F"), c);
  if (law == "rubber") {
    const double F = r.need("F"), a1 = r.need("a1"), a2 = r.need("a2"), lambda = r.need("lambda");
    return FrictionLaw::rubber(F, a1, a2, lambda, c);
  }
  if (law == "stribeck" || law == "lugre") {
    const double F = r.need("F"), Fs = r.need("Fs"), ws = r.need("ws"), delta = r.get("delta", 2);
    if (law == "stribeck") return FrictionLaw::stribeck(F, Fs, ws, delta, c);
    const double sigma0 = r.need("sigma0"), sigma1 = r.get("sigma1", 0);
    return FrictionLaw::lugre(F, Fs, ws, sigma0, sigma1, c, delta);
  }
  r.fail("unknown friction law '" + law + "' (known: coulomb, rubber, stribeck, lugre)");
  return FrictionLaw();
}

}  // namespace detail
}  // namespace flexdyn
