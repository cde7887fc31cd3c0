// Gait descriptors (contact/gait.hpp) on results whose steps are known by construction: a point
// mass whose strikes, states and actuator powers are written by hand, so that the period, the
// step length, the energies (1/2 m v^2 + m g z), the strike loss and the trapezoidal input work
// have closed forms; the energy of a pendulum; the zero-moment point; and the refusals.
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>

#include <cmath>

#include "test_models.hpp"

using namespace flexdyn;
using Catch::Matchers::Contains;

namespace {

constexpr double kG = 9.81, kMass = 3.0;

/// A point mass on x (prismatic) and z (prismatic), a contact "foot" at it against the ground.
ContactModel point_walker() {
  Model model;
  const int jx = model.add_joint(0, JointModelTpl<double>::make(JointType::Prismatic, Eigen::Vector3d::UnitX()), SE3(), "x");
  const int jz = model.add_joint(jx, JointModelTpl<double>::make(JointType::Prismatic, Eigen::Vector3d::UnitZ()), SE3(), "z");
  model.append_body(jz, Inertia(kMass, Eigen::Vector3d::Zero(), 0.01 * Eigen::Matrix3d::Identity()));
  flexdyn_test::add_body_frame(model, "body", jz);
  model.gravity.head<3>() = Eigen::Vector3d(0, 0, -kG);
  ContactModel cm(model);
  cm.add_contact(flexdyn_test::ground_point("foot", "body", Eigen::Vector3d(0, 0, -0.1), 0.0));
  return cm;
}

SimulationEvent strike(double t, double x, Eigen::Vector2d before, Eigen::Vector2d after) {
  SimulationEvent e;
  e.kind = SimulationEvent::Kind::Touchdown;
  e.t = t;
  e.contact_index = 0;
  e.contact_name = "foot";
  e.q = Eigen::Vector2d(x, 0.1);  // the foot on the ground
  e.v_before = before;
  e.v_after = after;
  return e;
}

double energy(const Eigen::Vector2d& v) { return 0.5 * kMass * v.squaredNorm() + kMass * kG * 0.1; }

}  // namespace

TEST_CASE("gait descriptors: steps, energies and work of strikes written by hand", "[contact][gait]") {
  const ContactModel cm = point_walker();
  SimulationResult res;
  res.t.resize(11);
  for (int k = 0; k < 11; ++k) res.t[k] = k / 10.0;  // 0.6 exactly the strike's time
  const Eigen::Vector2d a(1.0, -0.5), b(1.2, 0.3), c(0.9, -0.2), d(1.1, 0.1), e(0.8, -0.4), f(1.0, 0.2);
  res.events = {strike(0.2, 0.3, a, b), strike(0.6, 0.75, c, d), strike(1.0, 1.2, e, f)};
  SimulationEvent slip;  // other events do not cut steps
  slip.kind = SimulationEvent::Kind::Slip;
  slip.t = 0.4;
  res.events.insert(res.events.begin() + 1, slip);
  Eigen::MatrixXd power(11, 2);  // two actuators; the second's power negative: |p| counts
  for (Eigen::Index k = 0; k < 11; ++k) power.row(k) << res.t[k] * res.t[k], -1.0;

  const Gait g = compute_gait(cm, res, power);
  REQUIRE(g.steps.size() == 2);
  CHECK(g.total_mass == kMass);
  CHECK(g.gravity == Approx(kG).epsilon(1e-15));
  const GaitStep& s = g.steps[0];
  CHECK(s.stance == "foot");
  CHECK(s.period() == Approx(0.4));
  CHECK(s.length() == Approx(0.45));
  CHECK(s.speed() == Approx(0.45 / 0.4));
  CHECK(s.energy_after_strike == Approx(energy(b)).epsilon(1e-14));
  CHECK(s.energy_before_strike == Approx(energy(c)).epsilon(1e-14));
  CHECK(s.strike_loss == Approx(energy(c) - energy(d)).epsilon(1e-14));
  // trapezoid of t^2 + 1 on t = 0.2, 0.3, ..., 0.6: exact for the 1, t^2 over-estimated by h^2/6 per unit time
  const double h = 0.1, exact = (0.6 * 0.6 * 0.6 - 0.2 * 0.2 * 0.2) / 3 + 0.4;
  CHECK(s.input_work == Approx(exact + 0.4 * h * h / 6).epsilon(1e-12));
  CHECK(g.specific_resistance(s) == Approx(s.input_work / (kMass * kG * 0.45)).epsilon(1e-14));
  CHECK(&g.last() == &g.steps[1]);
  CHECK(g.steps[1].length() == Approx(0.45));
  CHECK(g.converged(1e-6, 2));  // both steps 0.4 s, 0.45 m
  CHECK_FALSE(g.converged(1e-6, 3));
  const Gait no_power = compute_gait(cm, res);
  CHECK(std::isnan(no_power.steps[0].input_work));
  res.events.back().q[0] = 1.3;  // a longer last step: no longer steady
  CHECK_FALSE(compute_gait(cm, res).converged(1e-6, 2));
}

TEST_CASE("gait descriptors: energy of a pendulum, the zero-moment point, the refusals", "[contact][gait]") {
  Model p;  // a point mass 0.7 m below a revolute joint about y
  const int j = p.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitY()), SE3(), "hinge");
  p.append_body(j, Inertia(2.0, Eigen::Vector3d(0, 0, -0.7), Eigen::Matrix3d::Zero()));
  p.gravity.head<3>() = Eigen::Vector3d(0, 0, -kG);
  Data d(p);
  const double th = 0.4, w = 1.5;
  const MechanicalEnergy e = mechanical_energy(p, d, Eigen::VectorXd::Constant(1, th), Eigen::VectorXd::Constant(1, w));
  CHECK(e.kinetic == Approx(0.5 * 2.0 * 0.49 * w * w).epsilon(1e-14));
  CHECK(e.potential == Approx(-2.0 * kG * 0.7 * std::cos(th)).epsilon(1e-14));

  CHECK(zero_moment_point(3.0, 150.0) == Approx(-0.02));
  CHECK(std::isnan(zero_moment_point(3.0, 0.0)));

  const ContactModel cm = point_walker();
  SimulationResult res;
  res.t = Eigen::VectorXd::LinSpaced(3, 0.0, 1.0);
  CHECK_THROWS_WITH(compute_gait(cm, res).last(), Contains("fewer than two heel strikes"));
  CHECK_THROWS_WITH(compute_gait(cm, res, Eigen::MatrixXd::Zero(4, 1)), Contains("actuator_power") && Contains("(3)"));
  CHECK_THROWS_WITH(compute_gait(cm, res, {}, 3), Contains("horizontal"));
  Data dc(cm.robot);
  CHECK_THROWS_WITH(contact_position(cm, dc, Eigen::VectorXd::Zero(2), 1), Contains("contact index 1"));
  CHECK(contact_position(cm, dc, Eigen::Vector2d(0.5, 0.3), 0).isApprox(Eigen::Vector3d(0.5, 0, 0.2)));
}
