// SaturatedController (simulation/saturated_controller.hpp): the inputs clipped to the limits give
// the closed-form motion under the limit forces; the contact-mode notices and the touchdown guard
// reach the inner controller; bad limits are refused by name.
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>

#include <cmath>
#include <limits>
#include <memory>

#include "../test_models.hpp"

using namespace flexdyn;
using Catch::Matchers::Contains;

namespace {

/// A free box of mass m (unit inertia), its body frame "box" at the centre of mass, with one
/// ground point at its centre (it stays open unless the box comes down to z = 0).
ContactModel box_on_ground(double m) {
  Model model;
  const int id = model.add_joint(0, JointModelTpl<double>::make(JointType::FreeFlyer, Eigen::Vector3d::UnitZ()), SE3(),
                                 "base");
  model.append_body(id, Inertia(m, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()));
  flexdyn_test::add_body_frame(model, "box", id);
  ContactModel cm(model);
  cm.add_contact(flexdyn_test::ground_point("bottom", "box", Eigen::Vector3d::Zero(), 1.0));
  return cm;
}

Eigen::VectorXd box_at(double z) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[2] = z;
  q[6] = 1;
  return q;
}

/// Asks for a constant input and counts what the simulation tells it.
class Recording : public Controller {
 public:
  explicit Recording(Eigen::VectorXd u, bool allow = true) : u_(std::move(u)), allow_(allow) {}
  void compute(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) override { u = u_; }
  void contact_modes_changed(double, const std::vector<ContactMode>&) override { ++notices; }
  bool touchdown_allowed(double, int) const override {
    ++guard_asked;
    return allow_;
  }
  int notices = 0;
  mutable int guard_asked = 0;

 private:
  Eigen::VectorXd u_;
  bool allow_;
};

SimulationOptions tight() { return flexdyn_test::tight_cvode(); }

}  // namespace

TEST_CASE("saturated controller: clipped inputs move a free box as the limit forces do (x = L t^2 / 2m)",
          "[simulation][saturation]") {
  const double m = 2.0, inf = std::numeric_limits<double>::infinity();
  const ContactModel cm = box_on_ground(m);
  Eigen::VectorXd ask(6), limit(6);
  ask << 100, -100, 0.5, 0, 0, 0;  // the z force 0.5 N is inside its limit: passed unchanged
  limit << 2, 5, inf, 1, 1, 1;
  auto sat = std::make_shared<SaturatedController>(std::make_shared<Recording>(ask), limit);
  Eigen::VectorXd t_out(3);
  t_out << 0.0, 0.25, 0.5;
  const SimulationResult res = simulate(cm, box_at(10), Eigen::VectorXd::Zero(6), t_out, sat.get(), tight());
  for (Eigen::Index k = 0; k < t_out.size(); ++k) {
    const double t = t_out[k];
    CHECK(res.q(k, 0) == Approx(2 / m * t * t / 2).margin(1e-9));
    CHECK(res.q(k, 1) == Approx(-5 / m * t * t / 2).margin(1e-9));
    CHECK(res.q(k, 2) == Approx(10 + (0.5 / m - 9.81) * t * t / 2).margin(1e-9));
    CHECK(res.u(k, 0) == 2.0);
    CHECK(res.u(k, 1) == -5.0);
    CHECK(res.u(k, 2) == 0.5);
  }
  CHECK(sat->calls() > 0);
  CHECK(sat->saturated_calls() == sat->calls());
}

TEST_CASE("saturated controller: the contact-mode notices and the touchdown guard reach the inner controller",
          "[simulation][saturation]") {
  const ContactModel cm = box_on_ground(1.0);
  const Eigen::VectorXd limit = Eigen::VectorXd::Constant(6, 1.0);
  const Eigen::Vector2d t_out(0.0, 0.3);  // dropped from 0.1 m: down at sqrt(0.2 / g) = 0.143 s
  auto landing = std::make_shared<Recording>(Eigen::VectorXd::Zero(6));
  SaturatedController sat(landing, limit);
  const SimulationResult res = simulate(cm, box_at(0.1), Eigen::VectorXd::Zero(6), t_out, &sat, tight());
  REQUIRE(res.events.size() >= 1);
  CHECK(res.events[0].kind == SimulationEvent::Kind::Touchdown);
  CHECK(res.events[0].t == Approx(std::sqrt(0.2 / 9.81)).epsilon(1e-6));
  CHECK(landing->notices >= 2);  // the start and the touchdown
  // the guard says no: the box passes through the ground unseen and falls freely
  auto ghost = std::make_shared<Recording>(Eigen::VectorXd::Zero(6), false);
  SaturatedController sat2(ghost, limit);
  const SimulationResult fall = simulate(cm, box_at(0.1), Eigen::VectorXd::Zero(6), t_out, &sat2, tight());
  CHECK(fall.events.empty());
  CHECK(fall.q(1, 2) == Approx(0.1 - 9.81 * 0.09 / 2).margin(1e-9));
  CHECK(ghost->guard_asked > 0);
}

TEST_CASE("saturated controller: bad limits and sizes are refused by name", "[simulation][saturation][errors]") {
  auto inner = std::make_shared<Recording>(Eigen::VectorXd::Zero(6));
  Eigen::VectorXd limit = Eigen::VectorXd::Ones(6);
  limit[3] = -1;
  CHECK_THROWS_WITH(SaturatedController(inner, limit), Contains("limit[3] = -1"));
  limit[3] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(SaturatedController(inner, limit), ArgumentError);
  CHECK_THROWS_WITH(SaturatedController(nullptr, Eigen::VectorXd::Ones(6)), Contains("null"));
  SaturatedController short_limit(inner, Eigen::VectorXd::Ones(3));
  Eigen::VectorXd u;
  CHECK_THROWS_WITH(short_limit.compute(0.0, box_at(1), Eigen::VectorXd::Zero(6), u),
                    Contains("gives 6 inputs, limit has 3"));
}
