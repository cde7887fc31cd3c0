// Friction laws (compliance/friction_law.hpp) against their closed forms: Coulomb and viscous
// levels, the seed's rubber law (eq 2.7) and its slope at rest (the autodiff scalar against the
// derivative by hand), its sector bounds, the Stribeck curve's ends, the regularisation's
// convergence, LuGre's steady state (the Stribeck curve) and presliding spring, the power
// friction takes out, and the refusals.
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>

#include <cmath>

using namespace flexdyn;
using Catch::Matchers::Contains;

namespace {

// seed 001 Fig 2.5 family: F 0.8 N m, a1 0.02 s/rad, a2 0.4, lambda 3 s/rad (a2 lambda > a1: the
// level falls from F at rest before the a1 term takes over)
FrictionLaw blade() { return FrictionLaw::rubber(0.8, 0.02, 0.4, 3.0); }

}  // namespace

TEST_CASE("friction law: Coulomb and viscous torques oppose the motion", "[friction]") {
  const FrictionLaw f = FrictionLaw::coulomb_viscous(2.0, 0.5);
  CHECK(friction_torque(f, 3.0) == Approx(-2.0 - 1.5));
  CHECK(friction_torque(f, -3.0) == Approx(2.0 + 1.5));
  CHECK(friction_torque(f, 0.0) == 0.0);
  CHECK(f.breakaway() == 2.0);
  CHECK(friction_torque(FrictionLaw::none(), 5.0) == 0.0);
}

TEST_CASE("friction law: the rubber law is eq 2.7, its slope at rest F (a2 lambda - a1) by the autodiff scalar",
          "[friction]") {
  const FrictionLaw f = blade();
  for (double w : {0.1, 0.5, 2.0, 10.0}) {
    const double level = 0.8 * (0.02 * w + 0.4 * (-1 + std::exp(-3.0 * w)) + 1);
    CHECK(friction_torque(f, w) == Approx(-level).epsilon(1e-14));
    CHECK(friction_torque(f, -w) == Approx(level).epsilon(1e-14));
    // d tau / d w for w > 0: -F (a1 - a2 lambda e^(-lambda w))
    const Dual t = friction_torque(f, Dual(w, 1.0));
    CHECK(t.deriv() == Approx(-0.8 * (0.02 - 0.4 * 3.0 * std::exp(-3.0 * w))).epsilon(1e-13));
  }
  CHECK(f.breakaway() == Approx(0.8));
  // the part beyond Coulomb, tau + F sgn w, lies in the sector [k_min, k_max] w with
  // k_min = -F a1 (w -> inf) and k_max = F (a2 lambda - a1) (w -> 0) (SPEC §2)
  const double k_min = -0.8 * 0.02, k_max = 0.8 * (0.4 * 3.0 - 0.02);
  double lo = 1e9, hi = -1e9;
  for (double w = 1e-6; w < 1e7; w *= 1.1) {  // at w the ratio is within F a2 / w of k_min
    const double ratio = (friction_torque(f, w) + 0.8) / w;
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
  }
  CHECK(lo >= k_min - 1e-12);
  CHECK(hi <= k_max + 1e-12);
  CHECK(lo == Approx(k_min).epsilon(1e-3));
  CHECK(hi == Approx(k_max).epsilon(1e-4));
}

TEST_CASE("friction law: the Stribeck curve runs from F_s at rest to F_c + c w", "[friction]") {
  const FrictionLaw f = FrictionLaw::stribeck(1.0, 1.5, 0.1, 2.0, 0.2);
  CHECK(f.breakaway() == 1.5);
  CHECK(friction_torque(f, 1e-9) == Approx(-1.5).epsilon(1e-9));
  CHECK(friction_torque(f, 2.0) == Approx(-1.0 - 0.5 * std::exp(-400.0) - 0.4).epsilon(1e-14));
  CHECK(friction_torque(f, 0.1) == Approx(-(1.0 + 0.5 * std::exp(-1.0)) - 0.02).epsilon(1e-14));
}

TEST_CASE("friction law: the regularised switch converges to the sliding law as epsilon shrinks", "[friction]") {
  const FrictionLaw f = blade();
  for (double eps : {1e-2, 1e-4}) {
    double worst = 0;
    for (double w = 10 * eps; w < 10; w *= 1.05) worst = std::max(worst, std::abs(regularised_friction_torque(f, w, eps) -
                                                                                  friction_torque(f, w)));
    CHECK(worst <= 0.8 * (1 - std::tanh(10.0)) * 1.0001);  // the level (<= F here) times 1 - tanh(w / eps)
  }
  CHECK(regularised_friction_torque(f, 0.0, 1e-3) == 0.0);
  // smooth through rest: its slope there is -F / epsilon (tanh' = 1)
  CHECK(regularised_friction_torque(f, Dual(0.0, 1.0), 1e-3).deriv() == Approx(-0.8 / 1e-3).epsilon(1e-12));
}

TEST_CASE("friction law: LuGre settles on the Stribeck curve and acts as the bristle spring at rest", "[friction]") {
  const FrictionLaw f = FrictionLaw::lugre(1.0, 1.5, 0.1, 1e4, 100.0, 0.2);
  // at constant w the bristle state settles at z = g(w) sgn(w) / sigma0 (RK4 on z' from 0)
  for (double w : {0.05, 0.3, -1.0}) {
    double z = 0;
    const double h = 1e-5;
    for (int k = 0; k < 20000; ++k) {
      const double k1 = lugre_bristle_rate(f, w, z), k2 = lugre_bristle_rate(f, w, z + h / 2 * k1);
      const double k3 = lugre_bristle_rate(f, w, z + h / 2 * k2), k4 = lugre_bristle_rate(f, w, z + h * k3);
      z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    const double level = friction_level(f, std::abs(w));
    CHECK(z == Approx(level * (w > 0 ? 1 : -1) / 1e4).epsilon(1e-9));
    CHECK(lugre_torque(f, w, z) == Approx(friction_torque(f, w)).epsilon(1e-8));
  }
  // at rest the bristles are a spring: tau = -(sigma0 z) and z' = 0
  CHECK(lugre_torque(f, 0.0, 1e-5) == Approx(-0.1));
  CHECK(lugre_bristle_rate(f, 0.0, 1e-5) == 0.0);
  CHECK(f.has_state());
}

TEST_CASE("friction law: sliding friction takes power out (-tau w >= 0)", "[friction]") {
  for (const FrictionLaw& f : {FrictionLaw::coulomb_viscous(1.0, 0.3), blade(), FrictionLaw::stribeck(1, 2, 0.5, 1, 0.1)})
    for (double w = -20; w <= 20; w += 0.01) CHECK(-friction_torque(f, w) * w >= 0.0);
}

TEST_CASE("friction law: bad coefficients are refused by name", "[friction][errors]") {
  CHECK_THROWS_WITH(FrictionLaw::coulomb_viscous(-1.0).check("motor"), Contains("motor: friction coulomb = -1"));
  CHECK_THROWS_WITH(FrictionLaw::coulomb_viscous(1.0, NAN).check("gear"), Contains("viscous"));
  CHECK_THROWS_WITH(FrictionLaw::stribeck(2.0, 1.0, 0.1).check("j1"), Contains("breakaway_level"));
  CHECK_THROWS_WITH(FrictionLaw::stribeck(1.0, 2.0, 0.0).check("j1"), Contains("stribeck_velocity"));
  CHECK_THROWS_WITH(FrictionLaw::lugre(1.0, 2.0, 0.1, 0.0, 1.0).check("j2"), Contains("sigma0"));
  CHECK_THROWS_WITH(FrictionLaw::rubber(1.0, 0.0, 1.5, 3.0).check("blade"), Contains("a2"));
  CHECK_THROWS_WITH(FrictionLaw::rubber(1.0, 0.01, 5.0, 3.0).check("blade"), Contains("goes negative"));
  CHECK_NOTHROW(blade().check("blade"));
  CHECK_NOTHROW(FrictionLaw::lugre(1.0, 1.5, 0.1, 1e4, 100.0).check("j"));
}
