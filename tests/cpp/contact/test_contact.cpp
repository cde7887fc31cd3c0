// Rigid contact dynamics and the impact map (contact/*) against closed forms: a body resting on
// the ground, a block sliding down an incline, plastic and elastic impacts (angular momentum about
// the contact point, the kinetic energy lost), redundant contacts; and the refusals.
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>

#include <cmath>

using namespace flexdyn;
using Catch::Matchers::Contains;

namespace {

constexpr double kG = 9.81;

/// Adds the body frame "box" of joint id.
void add_box_frame(Model& model, int id) {
  FrameTpl<double> f;
  f.name = "box";
  f.parent_joint = id;
  f.type = FrameType::Body;
  model.add_frame(f);
}

/// A free box of mass m, half sizes (a, b, c), its body frame "box" at the centre of mass.
Model free_box(double m, double a, double b, double c) {
  Model model;
  model.name = "box";
  const int id = model.add_joint(0, JointModelTpl<double>::make(JointType::FreeFlyer, Eigen::Vector3d::UnitZ()), SE3(),
                                 "base");
  const Eigen::Vector3d I = m / 3 * Eigen::Vector3d(b * b + c * c, a * a + c * c, a * a + b * b);
  model.append_body(id, Inertia(m, Eigen::Vector3d::Zero(), I.asDiagonal()));
  add_box_frame(model, id);
  return model;
}

Contact point_contact(const std::string& name, const Eigen::Vector3d& p, double mu = 1.0, double e = 0.0,
                      const Eigen::Vector3d& n = Eigen::Vector3d::UnitZ(), double offset = 0.0) {
  Contact c;
  c.name = name;
  c.frame = "box";
  c.point = p;
  c.normal = n;
  c.offset = offset;
  c.friction = mu;
  c.restitution = e;
  return c;
}

/// q of the free box at position p with orientation R.
Eigen::VectorXd box_q(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Eigen::VectorXd q(7);
  const Eigen::Quaterniond quat(R);
  q << p, quat.x(), quat.y(), quat.z(), quat.w();
  return q;
}

double kinetic_energy(const Eigen::MatrixXd& M, const Eigen::VectorXd& v) { return 0.5 * v.dot(M * v); }

}  // namespace

TEST_CASE("contact: a box resting on four corners carries its weight evenly (redundant rows)", "[contact]") {
  const double m = 2.0, a = 0.2, b = 0.1, c = 0.05;
  ContactModel cm(free_box(m, a, b, c));
  int k = 0;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) cm.add_contact(point_contact("c" + std::to_string(k++), {sx * a, sy * b, -c}));
  ContactData cd(cm);
  const Eigen::VectorXd q = box_q({0, 0, c}), v = Eigen::VectorXd::Zero(6), tau = Eigen::VectorXd::Zero(6);
  const std::vector<ContactMode> stick(4, ContactMode::Stick);
  REQUIRE(contact_gaps(cm, cd, q).cwiseAbs().maxCoeff() < 1e-15);
  const Eigen::VectorXd& ddq = contact_forward_dynamics(cm, cd, q, v, tau, stick);
  CHECK(ddq.norm() < 1e-12);
  CHECK(cd.rank == 6);  // 12 rows, 6 independent
  for (int i = 0; i < 4; ++i) {
    CHECK(cd.normal_force[i] == Approx(m * kG / 4).epsilon(1e-12));
    CHECK(cd.tangential_force.row(i).norm() < 1e-10);
  }
}

TEST_CASE("contact: a block on an incline sticks below tan(theta) = mu and slides at g (sin - mu cos) above", "[contact]") {
  const double m = 1.5, mu = 0.4;
  for (double theta : {0.3, 0.5}) {  // tan 0.3 = 0.31 < mu < tan 0.5 = 0.55
    const Eigen::Vector3d n(-std::sin(theta), 0, std::cos(theta));  // plane through the origin, rising along +x
    ContactModel cm(free_box(m, 0.1, 0.1, 0.1));
    // the contact at the centre of mass: friction makes no moment, the block translates
    cm.add_contact(point_contact("block", Eigen::Vector3d::Zero(), mu, 0.0, n));
    ContactData cd(cm);
    const Eigen::VectorXd q = box_q(Eigen::Vector3d::Zero()), v = Eigen::VectorXd::Zero(6);
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(6);
    contact_forward_dynamics(cm, cd, q, v, tau, {ContactMode::Stick});
    const double fn = cd.normal_force[0], ft = cd.tangential_force.row(0).norm();
    CHECK(fn == Approx(m * kG * std::cos(theta)).epsilon(1e-12));
    CHECK(ft == Approx(m * kG * std::sin(theta)).epsilon(1e-12));
    const bool sticks = ft <= mu * fn;
    CHECK(sticks == (std::tan(theta) <= mu));
    if (sticks) continue;
    // slides down the slope (direction -t where t = (cos, 0, sin) is the upward slope direction)
    const Eigen::Matrix3d B = contact_basis(n);
    const Eigen::Vector3d down(-std::cos(theta), 0, -std::sin(theta));
    cd.slip_direction[0] = Eigen::Vector2d(B.col(0).dot(down), B.col(1).dot(down));
    const Eigen::VectorXd& a = contact_forward_dynamics(cm, cd, q, v, tau, {ContactMode::Slide});
    const Eigen::Vector3d acc = a.head<3>();
    CHECK(acc.dot(down) == Approx(kG * (std::sin(theta) - mu * std::cos(theta))).epsilon(1e-12));
    CHECK(std::abs(acc.dot(n)) < 1e-12);
    CHECK(a.tail<3>().norm() < 1e-12);
    CHECK(cd.normal_force[0] == Approx(m * kG * std::cos(theta)).epsilon(1e-12));
    CHECK(cd.tangential_force.row(0).norm() == Approx(mu * cd.normal_force[0]).epsilon(1e-12));
  }
}

TEST_CASE("contact: a plastic impact keeps the angular momentum about the contact point and loses the closed-form energy",
          "[contact]") {
  const double m = 3.0, a = 0.3, b = 0.2, c = 0.1;
  ContactModel cm(free_box(m, a, b, c));
  const Eigen::Vector3d corner(a, -b, -c);
  cm.add_contact(point_contact("corner", corner));
  ContactData cd(cm);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  const Eigen::Vector3d p = Eigen::Vector3d(0.1, 0.2, 0) - R * corner;  // the corner touches the ground
  const Eigen::VectorXd q = box_q(p, R);
  Eigen::VectorXd v(6);
  v << 0.4, -0.2, -1.5, 0.7, -0.3, 0.5;  // local [v; w]
  REQUIRE(std::abs(contact_gaps(cm, cd, q)[0]) < 1e-15);
  const Eigen::VectorXd vp = contact_impulse(cm, cd, q, v, {ContactMode::Stick});
  // the corner is at rest after the impact
  contact_gaps(cm, cd, q, vp);
  CHECK(cd.velocity.row(0).norm() < 1e-12);
  // angular momentum about the contact point, world axes: R (I w) + (x_com - x_P) x m v_com
  const Inertia& body = cm.robot.inertias[1];
  const Eigen::Vector3d xP = p + R * corner;
  auto L = [&](const Eigen::VectorXd& vel) {
    const Eigen::Vector3d vcom = R * vel.head<3>();
    return Eigen::Vector3d(R * (body.I_c * vel.tail<3>()) + (p - xP).cross(m * vcom) );
  };
  CHECK((L(vp) - L(v)).norm() < 1e-12 * L(v).norm());
  // T- - T+ = 1/2 (J v-)^T (J M^-1 J^T)^-1 (J v-)
  contact_rows(cm, cd, q, v, {ContactMode::Stick});
  Data d(cm.robot);
  const Eigen::MatrixXd M = crba(cm.robot, d, q);
  const Eigen::VectorXd Jv = cd.J * v;
  const Eigen::MatrixXd G = cd.J * M.inverse() * cd.J.transpose();
  const double lost = 0.5 * Jv.dot(G.inverse() * Jv);
  CHECK(kinetic_energy(M, v) - kinetic_energy(M, vp) == Approx(lost).epsilon(1e-12));
  CHECK(lost > 0);
  // the impulse points into the box's side of the plane
  CHECK(cd.normal_force[0] > 0);
}

TEST_CASE("contact: restitution e reverses the normal velocity of a dropped ball by e and keeps its energy at e = 1",
          "[contact]") {
  const double m = 0.5, r = 0.1;
  for (double e : {0.0, 0.5, 1.0}) {
    ContactModel cm(free_box(m, r, r, r));
    cm.add_contact(point_contact("bottom", {0, 0, -r}, 0.0, e));  // frictionless
    ContactData cd(cm);
    const Eigen::VectorXd q = box_q({0, 0, r});
    Eigen::VectorXd v = Eigen::VectorXd::Zero(6);
    v[0] = 0.3;   // sliding along x
    v[2] = -2.0;  // falling
    const Eigen::VectorXd vp = contact_impulse(cm, cd, q, v, {ContactMode::Slide});
    CHECK(vp[2] == Approx(2.0 * e).epsilon(1e-12).margin(1e-14));
    CHECK(vp[0] == Approx(0.3).epsilon(1e-12));  // mu = 0: the tangential velocity is kept
    CHECK(cd.normal_force[0] == Approx(m * 2.0 * (1 + e)).epsilon(1e-12));
  }
}

TEST_CASE("contact: flat contacts weld a frame (6 rows) and carry the body's weight", "[contact]") {
  const double m = 4.0;
  ContactModel cm(free_box(m, 0.2, 0.1, 0.05));
  Contact sole;
  sole.name = "sole";
  sole.type = ContactType::Flat;
  sole.frame = "box";
  sole.point = Eigen::Vector3d(0.05, 0, -0.05);  // off the centre of mass: a moment too
  cm.add_contact(sole);
  ContactData cd(cm);
  const Eigen::VectorXd q = box_q({0, 0, 0.05});
  Eigen::VectorXd v = Eigen::VectorXd::Zero(6), tau = Eigen::VectorXd::Zero(6);
  const Eigen::VectorXd& a = contact_forward_dynamics(cm, cd, q, v, tau, {ContactMode::Stick});
  CHECK(a.norm() < 1e-12);
  CHECK(cd.rank == 6);
  CHECK(cd.normal_force[0] == Approx(m * kG).epsilon(1e-12));
  // the wrench at the sole balances gravity at the centre of mass: moment about y = x_off * m g
  CHECK(cd.lambda[4] == Approx(0.05 * m * kG).epsilon(1e-12));
}

TEST_CASE("contact: bad contacts and modes are refused with the contact named", "[contact]") {
  ContactModel cm(free_box(1.0, 0.1, 0.1, 0.1));
  Contact c = point_contact("foot", Eigen::Vector3d::Zero());
  c.frame = "no_such_link";
  CHECK_THROWS_WITH(cm.add_contact(c), Contains("foot") && Contains("no_such_link"));
  c = point_contact("foot", Eigen::Vector3d::Zero(), -0.1);
  CHECK_THROWS_WITH(cm.add_contact(c), Contains("foot") && Contains("mu"));
  c = point_contact("foot", Eigen::Vector3d::Zero(), 0.5, 1.5);
  CHECK_THROWS_WITH(cm.add_contact(c), Contains("foot") && Contains("restitution"));
  c = point_contact("foot", Eigen::Vector3d::Zero(), 0.5, 0.0, Eigen::Vector3d::Zero());
  CHECK_THROWS_WITH(cm.add_contact(c), Contains("foot") && Contains("normal"));
  c = point_contact("foot", Eigen::Vector3d(NAN, 0, 0));
  CHECK_THROWS_WITH(cm.add_contact(c), Contains("foot") && Contains("non-finite"));
  cm.add_contact(point_contact("foot", Eigen::Vector3d::Zero()));
  CHECK_THROWS_WITH(cm.add_contact(point_contact("foot", Eigen::Vector3d::Zero())), Contains("already exists"));
  CHECK_THROWS_WITH(cm.contact_id("hand"), Contains("hand") && Contains("'foot'"));
  Contact flat = point_contact("sole", Eigen::Vector3d::Zero());
  flat.type = ContactType::Flat;
  cm.add_contact(flat);
  ContactData cd(cm);
  const Eigen::VectorXd q = box_q(Eigen::Vector3d::Zero()), v = Eigen::VectorXd::Zero(6);
  CHECK_THROWS_WITH(contact_forward_dynamics(cm, cd, q, v, v, {ContactMode::Stick}), Contains("one mode per contact"));
  CHECK_THROWS_WITH(contact_forward_dynamics(cm, cd, q, v, v, {ContactMode::Open, ContactMode::Slide}),
                    Contains("sole") && Contains("flat"));
  Eigen::VectorXd bad = v;
  bad[1] = NAN;
  CHECK_THROWS_WITH(contact_forward_dynamics(cm, cd, q, bad, v, {ContactMode::Open, ContactMode::Open}),
                    Contains("v has non-finite"));
}

namespace {

Eigen::VectorXd times(double t_end, int n) { return Eigen::VectorXd::LinSpaced(n, 0.0, t_end); }

}  // namespace

TEST_CASE("contact simulation: a bouncing ball lands at the closed-form times and comes to rest", "[contact][simulation]") {
  const double m = 0.5, r = 0.1, h = 1.0, e = 0.5;
  ContactModel cm(free_box(m, r, r, r));
  cm.add_contact(point_contact("bottom", {0, 0, -r}, 0.0, e));
  const Eigen::VectorXd q0 = box_q({0, 0, r + h}), v0 = Eigen::VectorXd::Zero(6);
  const double T1 = std::sqrt(2 * h / kG);
  for (auto method : {SimulationOptions::Method::Erk, SimulationOptions::Method::CvodeBdf, SimulationOptions::Method::RK4}) {
    SimulationOptions o;
    o.method = method;
    o.rtol = 1e-11;
    o.atol = 1e-12;
    o.step = 1e-3;
    const SimulationResult res = simulate(cm, q0, v0, times(2.0, 401), nullptr, o);
    std::vector<const SimulationEvent*> landings;
    for (const auto& ev : res.events)
      if (ev.kind == SimulationEvent::Kind::Touchdown) landings.push_back(&ev);
    REQUIRE(landings.size() > 8);
    const double tol = method == SimulationOptions::Method::CvodeBdf ? 1e-7 : 1e-9;
    double t_k = T1;
    for (int k = 0; k < 8; ++k) {  // t_k = T1 (1 + 2 e + ... + 2 e^k); the landing speed sqrt(2 g h) e^k
      CHECK(landings[static_cast<std::size_t>(k)]->t == Approx(t_k).epsilon(tol));
      CHECK(-landings[static_cast<std::size_t>(k)]->v_before[2] == Approx(std::sqrt(2 * kG * h) * std::pow(e, k)).epsilon(1e-6));
      CHECK(landings[static_cast<std::size_t>(k)]->v_after[2] == Approx(std::sqrt(2 * kG * h) * std::pow(e, k + 1)).epsilon(1e-6));
      t_k += 2 * T1 * std::pow(e, k + 1);
    }
    // it ends at rest on the ground (contact_rest_speed ends the ever shorter bounces), carrying its weight
    const Eigen::Index last = res.t.size() - 1;
    CHECK(res.q(last, 2) == Approx(r).epsilon(1e-9));
    CHECK(res.contact_mode(last, 0) != 0);
    CHECK(res.normal_force(last, 0) == Approx(m * kG).epsilon(1e-9));
    CHECK(res.normal_force(0, 0) == 0);
  }
}

TEST_CASE("contact simulation: a rod striking at a slant that would need a pull to stick slides through the impact",
          "[contact][simulation]") {
  // A thin rod (half length c, mass m) leaning at theta lands on its tip moving fast sideways.
  // Stopping the tip would take a negative normal impulse (K the tip's inverse inertia: the stick
  // impulse is -K^-1 v), so the tip slides: Lambda = Lambda_n (n - mu s), s the slip direction,
  // with n . (v + K Lambda) = 0 (the normal velocity stopped), and the normal impulse is positive.
  const double m = 1.0, c = 0.5, w = 0.02, theta = 0.6, mu = 0.5;
  ContactModel cm(free_box(m, w, w, c));
  cm.add_contact(point_contact("tip", {0, 0, -c}, mu));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d r = R * Eigen::Vector3d(0, 0, -c);  // centre to tip, world
  const Eigen::Vector3d vel(2.0, 0, -0.3);
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(6);
  v0.head<3>() = R.transpose() * vel;  // the free flyer's linear velocity, body frame
  const Eigen::VectorXd q0 = box_q(-r, R);
  const Eigen::Vector3d I_b = m / 3 * Eigen::Vector3d(w * w + c * c, w * w + c * c, 2 * w * w);
  const Eigen::Matrix3d I_w = R * I_b.asDiagonal() * R.transpose();
  Eigen::Matrix3d rx;
  rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  const Eigen::Matrix3d K = Eigen::Matrix3d::Identity() / m - rx * I_w.inverse() * rx;
  const Eigen::Vector3d stick = -K.inverse() * vel;
  REQUIRE(stick.z() < 0);  // sticking would pull
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ(), slip = Eigen::Vector3d(vel.x(), vel.y(), 0).normalized();
  const double lambda_n = -vel.z() / n.dot(K * (n - mu * slip));
  REQUIRE(lambda_n > 0);
  SimulationOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  o.method = SimulationOptions::Method::Erk;
  const SimulationResult res = simulate(cm, q0, v0, times(0.01, 3), nullptr, o);
  REQUIRE(res.events.size() >= 2);
  CHECK(res.events[0].kind == SimulationEvent::Kind::Touchdown);
  CHECK(res.events[0].normal_impulse == Approx(lambda_n).epsilon(1e-9));
  CHECK(res.events[1].kind == SimulationEvent::Kind::Slip);
  CHECK_THAT(res.events[1].cause, Contains("if it stuck: slides"));
  // the tip stopped on the ground, still sliding the way it went
  ContactData cd(cm);
  contact_gaps(cm, cd, q0, res.events[0].v_after);
  CHECK(std::abs(cd.velocity(0, 2)) < 1e-12);
  CHECK(cd.velocity.row(0).head<2>().dot(slip.head<2>()) > 0);
}

TEST_CASE("contact simulation: a block on an incline stays below tan theta = mu and slides by g (sin - mu cos) t^2 / 2 above",
          "[contact][simulation]") {
  const double m = 1.2, mu = 0.4;
  for (double theta : {0.3, 0.5}) {
    const Eigen::Vector3d n(-std::sin(theta), 0, std::cos(theta));
    ContactModel cm(free_box(m, 0.1, 0.1, 0.1));
    cm.add_contact(point_contact("block", Eigen::Vector3d::Zero(), mu, 0.0, n));
    SimulationOptions o;
    o.method = SimulationOptions::Method::Erk;
    o.rtol = 1e-10;
    o.atol = 1e-12;
    const SimulationResult res = simulate(cm, box_q(Eigen::Vector3d::Zero()), Eigen::VectorXd::Zero(6), times(1.0, 11),
                                          nullptr, o);
    const Eigen::Vector3d down(-std::cos(theta), 0, -std::sin(theta));
    const double s = res.q.row(10).head<3>().dot(down);
    if (std::tan(theta) <= mu) {
      CHECK(std::abs(s) < 1e-12);
      CHECK(res.events.empty());
      CHECK(res.contact_mode(10, 0) == 1);
    } else {
      CHECK(s == Approx(0.5 * kG * (std::sin(theta) - mu * std::cos(theta))).epsilon(1e-9));
      REQUIRE(res.events.size() == 1);  // slips at the start
      CHECK(res.events[0].kind == SimulationEvent::Kind::Slip);
      CHECK(res.events[0].contact_name == "block");
      CHECK(res.contact_mode(10, 0) == 2);
      CHECK(res.tangential_force.row(10).norm() == Approx(mu * res.normal_force(10, 0)).epsilon(1e-9));
    }
  }
}

TEST_CASE("contact simulation: bad initial states and unresolvable modes are named errors", "[contact][simulation]") {
  ContactModel cm(free_box(1.0, 0.1, 0.1, 0.1));
  cm.add_contact(point_contact("bottom", {0, 0, -0.1}));
  SimulationOptions o;
  o.method = SimulationOptions::Method::Erk;
  // the point starts 1 cm inside the ground
  CHECK_THROWS_WITH(simulate(cm, box_q({0, 0, 0.09}), Eigen::VectorXd::Zero(6), times(0.1, 3), nullptr, o),
                    Contains("bottom") && Contains("inside its plane"));
  o.method = SimulationOptions::Method::IdaBdf;
  CHECK_THROWS_WITH(simulate(cm, box_q({0, 0, 0.1}), Eigen::VectorXd::Zero(6), times(0.1, 3), nullptr, o),
                    Contains("cvode, erk, dirk, rk4 or auto"));
  // Painleve's rod: a thin rod sliding on its tip with mu = 3 at 30 degrees has no consistent rigid
  // contact forces (the sliding contact's normal force would have to pull, yet opened it accelerates
  // into the ground): a SimulationError naming the contact, not a hang
  const double L = 0.5, theta = M_PI / 6;
  Model rod;
  rod.name = "rod";
  const int id = rod.add_joint(0, JointModelTpl<double>::make(JointType::FreeFlyer, Eigen::Vector3d::UnitZ()), SE3(), "base");
  rod.append_body(id, Inertia(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-6, L * L / 3, L * L / 3).asDiagonal()));
  FrameTpl<double> f;
  f.name = "box";
  f.parent_joint = id;
  f.type = FrameType::Body;
  rod.add_frame(f);
  bool refused = false;
  for (double dir : {1.0, -1.0}) {
    ContactModel pc(rod);
    pc.add_contact(point_contact("tip", {-L, 0, 0}, 3.0));
    const Eigen::Matrix3d R = Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d p = -R * Eigen::Vector3d(-L, 0, 0);  // the tip at the origin
    Eigen::VectorXd v = Eigen::VectorXd::Zero(6);
    v.head<3>() = R.transpose() * Eigen::Vector3d(dir * 2.0, 0, 0);  // sliding along x
    o.method = SimulationOptions::Method::Erk;
    try {
      simulate(pc, box_q(p, R), v, times(0.2, 5), nullptr, o);
    } catch (const SimulationError& e) {
      refused = true;
      CHECK_THAT(e.what(), Contains("'tip'") && Contains("no consistent solution"));
    }
  }
  CHECK(refused);
}

namespace {

/// A block of mass m that translates along x and z only (prismatic joints), its body frame "box".
Model translating_block(double m) {
  Model model;
  model.name = "block";
  const int x = model.add_joint(0, JointModelTpl<double>::make(JointType::Prismatic, Eigen::Vector3d::UnitX()), SE3(), "x");
  const int z = model.add_joint(x, JointModelTpl<double>::make(JointType::Prismatic, Eigen::Vector3d::UnitZ()), SE3(), "z");
  model.append_body(z, Inertia(m, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 1e-3));
  add_box_frame(model, z);
  return model;
}

/// A block's thruster that answers the contact modes it is told: a horizontal push of 2 mu m g while
/// the bottom sticks (to break it loose), and from the first time it hears of a slide on, an upward
/// pull of 2 m g (`latch`; without it the pull lasts only while the contact is closed).
struct ModeThruster : Controller {
  double m, mu;
  bool latch, pulling = false;
  ContactMode told = ContactMode::Open;
  ModeThruster(double mass, double friction, bool latched) : m(mass), mu(friction), latch(latched) {}
  void contact_modes_changed(double, const std::vector<ContactMode>& modes) override {
    told = modes[0];
    if (told == ContactMode::Slide) pulling = true;
  }
  void compute(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) override {
    u = Eigen::VectorXd::Zero(2);
    if (latch ? pulling : told != ContactMode::Open) {
      u[1] = 2 * m * kG;
    } else if (told == ContactMode::Stick) {
      u[0] = 2 * mu * m * kG;
    }
  }
};

}  // namespace

TEST_CASE("contact simulation: the modes are settled again with the inputs a controller gives in the new modes",
          "[contact][simulation]") {
  const double m = 2.0, r = 0.1, mu = 0.5;
  ContactModel cm(translating_block(m));
  cm.add_contact(point_contact("bottom", {0, 0, -r}, mu));
  const Eigen::Vector2d q0(0, r), v0 = Eigen::Vector2d::Zero();
  SimulationOptions o;
  o.method = SimulationOptions::Method::Erk;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  // the push breaks the block loose (stick -> slide); told of the slide the thruster pulls up with
  // 2 m g, so the block must leave the ground at once and rise at g: z = r + g t^2 / 2, the contact
  // never pulling (settled only with the push's inputs, it stayed on the ground at lambda_n = -m g)
  ModeThruster thruster(m, mu, true);
  const SimulationResult res = simulate(cm, q0, v0, times(0.2, 5), &thruster, o);
  std::vector<SimulationEvent::Kind> kinds;
  for (const auto& e : res.events) {
    CHECK(e.t == 0.0);
    kinds.push_back(e.kind);
  }
  CHECK(kinds == std::vector<SimulationEvent::Kind>{SimulationEvent::Kind::Slip, SimulationEvent::Kind::LiftOff});
  for (Eigen::Index k = 0; k < res.t.size(); ++k) {
    CHECK(res.normal_force(k, 0) >= 0.0);
    CHECK(res.q(k, 1) == Approx(r + 0.5 * kG * res.t[k] * res.t[k]).epsilon(1e-9));
    CHECK(std::abs(res.q(k, 0)) < 1e-12);  // lifted before the push could move it
  }
  // a thruster that pulls only while the contact is closed has no consistent modes: closed it
  // pulls the block off, open it lets it rest on the ground again -> a named SimulationError, no hang
  ModeThruster flicker(m, mu, false);
  CHECK_THROWS_WITH(simulate(cm, q0, v0, times(0.2, 5), &flicker, o),
                    Contains("do not settle") && Contains("'bottom'"));
}

namespace {

/// CVODE on the compliant contact formulation at tolerances (rtol, atol).
SimulationOptions compliant_cvode(double rtol, double atol) {
  SimulationOptions o;
  o.method = SimulationOptions::Method::CvodeBdf;
  o.contact_model = SimulationOptions::ContactFormulation::Compliant;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

}  // namespace

TEST_CASE("compliant contact: a box settles on its corners with the rigid forces and the Hertz penetration",
          "[contact][compliant]") {
  const double m = 2.0, a = 0.2, b = 0.1, c = 0.05, k = 1e6;
  ContactModel cm(free_box(m, a, b, c));
  int n = 0;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      Contact ct = point_contact("c" + std::to_string(n++), {sx * a, sy * b, -c}, 0.8);
      ct.stiffness = k;
      ct.dissipation = 5.0;  // heavily damped: it settles within the second
      cm.add_contact(ct);
    }
  const SimulationOptions o = compliant_cvode(1e-9, 1e-11);
  const SimulationResult res = simulate(cm, box_q({0, 0, c}), Eigen::VectorXd::Zero(6), times(1.0, 11), nullptr, o);
  const double d = std::pow(m * kG / 4 / k, 2.0 / 3.0);  // k d^1.5 = m g / 4
  CHECK(res.q(10, 2) == Approx(c - d).epsilon(1e-6));
  for (int i = 0; i < 4; ++i) CHECK(res.normal_force(10, i) == Approx(m * kG / 4).epsilon(1e-6));
  CHECK(res.events.empty());
  // the rigid formulation's forces are the same (contact_forward_dynamics: m g / 4 on each corner), and
  // the rigid position is the limit: 100 times the stiffness, 100^(2/3) = 21.5 times less penetration
  ContactModel stiff(free_box(m, a, b, c));
  for (const Contact& ct : cm.contacts) {
    Contact s = ct;
    s.stiffness = 100 * k;
    stiff.add_contact(s);
  }
  const SimulationResult r2 = simulate(stiff, box_q({0, 0, c}), Eigen::VectorXd::Zero(6), times(1.0, 11), nullptr, o);
  CHECK((c - r2.q(10, 2)) * std::pow(100.0, 2.0 / 3.0) == Approx(c - res.q(10, 2)).epsilon(1e-5));
}

TEST_CASE("compliant contact: a sliding block converges to the rigid closed form as the friction's regularisation "
          "vanishes, a sticking one creeps at the regularisation's speed", "[contact][compliant]") {
  const double m = 1.0, mu = 0.4, vs = 1e-3, k = 1e6;
  double previous = 1e300;
  // while the block is slower than a few stiction speeds its friction is below mu f_n
  for (double stiction : {1e-2, 1e-3, 1e-4}) {
    const double theta = 0.5;  // above the friction angle: slides
    const Eigen::Vector3d n(-std::sin(theta), 0, std::cos(theta));
    ContactModel cm(free_box(m, 0.1, 0.1, 0.1));
    Contact ct = point_contact("block", Eigen::Vector3d::Zero(), mu, 0.0, n);
    ct.stiffness = k;
    ct.dissipation = 2.0;
    ct.stiction_speed = stiction;
    cm.add_contact(ct);
    const double d = std::pow(m * kG * std::cos(theta) / k, 2.0 / 3.0);  // its static penetration
    const SimulationOptions o = compliant_cvode(1e-9, 1e-12);
    const SimulationResult res = simulate(cm, box_q(-d * n), Eigen::VectorXd::Zero(6), times(1.0, 11), nullptr, o);
    const Eigen::Vector3d down(-std::cos(theta), 0, -std::sin(theta));
    const double s = res.q.row(10).head<3>().dot(down), rigid = 0.5 * kG * (std::sin(theta) - mu * std::cos(theta));
    const double err = std::abs(s / rigid - 1);
    CHECK(err < 0.5 * previous);
    previous = err;
    CHECK(res.normal_force(10, 0) == Approx(m * kG * std::cos(theta)).epsilon(1e-6));
    CHECK(res.contact_mode(10, 0) == 2);
  }
  CHECK(previous < 1e-3);
  // below the friction angle: the regularised friction balances the slope at the creep speed
  const double theta = 0.3;
  const Eigen::Vector3d n(-std::sin(theta), 0, std::cos(theta));
  ContactModel cm(free_box(m, 0.1, 0.1, 0.1));
  Contact ct = point_contact("block", Eigen::Vector3d::Zero(), mu, 0.0, n);
  ct.stiffness = k;
  ct.dissipation = 2.0;
  ct.stiction_speed = vs;
  cm.add_contact(ct);
  const SimulationOptions o = compliant_cvode(1e-9, 1e-12);
  const double d = std::pow(m * kG * std::cos(theta) / k, 2.0 / 3.0);
  const SimulationResult res = simulate(cm, box_q(-d * n), Eigen::VectorXd::Zero(6), times(1.0, 11), nullptr, o);
  const double t = std::tan(theta), creep = vs * t / std::sqrt(mu * mu - t * t);
  const Eigen::Vector3d down(-std::cos(theta), 0, -std::sin(theta));
  CHECK(res.v.row(10).head<3>().dot(down) == Approx(creep).epsilon(1e-4));
  CHECK(res.contact_mode(10, 0) == 1);
}

namespace {

/// A platform on a vertical prismatic joint ("lift", frame "platform", its top at the frame's
/// origin) or a turntable turning about z ("turn", frame "platform"), and a free box (frame "box").
Model platform_and_box(bool turntable, double Mp, double m, double a) {
  Model model;
  model.name = turntable ? "turntable_and_box" : "lift_and_box";
  const int p = model.add_joint(0, JointModelTpl<double>::make(turntable ? JointType::Revolute : JointType::Prismatic,
                                                               Eigen::Vector3d::UnitZ()), SE3(), turntable ? "turn" : "lift");
  model.append_body(p, Inertia(Mp, Eigen::Vector3d(0, 0, -0.05), 0.3 * Eigen::Matrix3d::Identity()));
  const int b = model.add_joint(0, JointModelTpl<double>::make(JointType::FreeFlyer, Eigen::Vector3d::UnitZ()), SE3(), "base");
  model.append_body(b, Inertia(m, Eigen::Vector3d::Zero(), (m * a * a / 1.5) * Eigen::Matrix3d::Identity()));
  for (const auto& [name, joint] : {std::pair<const char*, int>{"platform", p}, {"box", b}}) {
    FrameTpl<double> f;
    f.name = name;
    f.parent_joint = joint;
    f.type = FrameType::Body;
    model.add_frame(f);
  }
  return model;
}

/// The box's four bottom corners (half size a) against the platform's top.
ContactModel box_on_platform(const Model& model, double a) {
  ContactModel cm(model);
  int k = 0;
  for (double x : {-a, a})
    for (double y : {-a, a}) {
      Contact c = point_contact("corner" + std::to_string(k++), {x, y, -a}, 0.8);
      c.surface = "platform";
      cm.add_contact(c);
    }
  return cm;
}

}  // namespace

TEST_CASE("contact on a link: a box on a lifting platform is pushed by m (g + a) and moves with it",
          "[contact][surface]") {
  const double Mp = 3.0, m = 2.0, a = 0.1, lift = 1.7;
  const ContactModel cm = box_on_platform(platform_and_box(false, Mp, m, a), a);
  ContactData cd(cm);
  Eigen::VectorXd q(8), v = Eigen::VectorXd::Zero(7), tau = Eigen::VectorXd::Zero(7);
  q << 0.4, box_q({0.02, -0.03, 0.4 + a});
  REQUIRE(contact_gaps(cm, cd, q).cwiseAbs().maxCoeff() < 1e-14);
  tau[0] = (Mp + m) * (kG + lift);  // the lift's force: platform and box accelerate together at `lift`
  const std::vector<ContactMode> stick(4, ContactMode::Stick);
  const Eigen::VectorXd ddq = contact_forward_dynamics(cm, cd, q, v, tau, stick);
  CHECK(ddq[0] == Approx(lift).epsilon(1e-12));
  CHECK(ddq[3] == Approx(lift).epsilon(1e-12));  // the box's z (its axes are the world's)
  CHECK(cd.normal_force.sum() == Approx(m * (kG + lift)).epsilon(1e-12));
  for (int k = 0; k < 4; ++k) CHECK(cd.tangential_force.row(k).norm() < 1e-9);
  // the box's weight loads the platform: with the box's forces gone the lift would accelerate faster
  const Eigen::VectorXd free = contact_forward_dynamics(cm, cd, q, v, tau, std::vector<ContactMode>(4, ContactMode::Open));
  CHECK(free[0] == Approx((Mp + m) * (kG + lift) / Mp - kG).epsilon(1e-12));
}

TEST_CASE("contact on a link: a box riding a turntable needs the centripetal force m w^2 r and no torque",
          "[contact][surface]") {
  const double Mp = 5.0, m = 1.5, a = 0.05, r = 0.6, w = 2.5;
  const ContactModel cm = box_on_platform(platform_and_box(true, Mp, m, a), a);
  ContactData cd(cm);
  Eigen::VectorXd q(8), v(7);
  q << 0.0, box_q({r, 0, a});
  v << w, 0, w * r, 0, 0, 0, w;  // the table turning at w, the box carried with it (body-frame twist)
  contact_gaps(cm, cd, q, v);
  CHECK(cd.gap.cwiseAbs().maxCoeff() < 1e-14);
  CHECK(cd.velocity.cwiseAbs().maxCoeff() < 1e-12);  // at rest on the table
  const Eigen::VectorXd ddq = contact_forward_dynamics(cm, cd, q, v, Eigen::VectorXd::Zero(7),
                                                       std::vector<ContactMode>(4, ContactMode::Stick));
  // uniform circular motion: the table keeps turning, the box's body-frame twist stays constant
  CHECK(ddq.cwiseAbs().maxCoeff() < 1e-9);
  Eigen::Vector2d ft = Eigen::Vector2d::Zero();
  for (int k = 0; k < 4; ++k) ft += cd.tangential_force.row(k).transpose();
  CHECK(ft.x() == Approx(-m * w * w * r).epsilon(1e-10));  // toward the axis
  CHECK(std::abs(ft.y()) < 1e-9);
  CHECK(cd.normal_force.sum() == Approx(m * kG).epsilon(1e-10));
}

TEST_CASE("contact on a link: a box landing on a rising platform ends moving with it, momentum kept",
          "[contact][surface]") {
  const double Mp = 3.0, m = 2.0, a = 0.1, up = 0.5, down = -1.2;
  const ContactModel cm = box_on_platform(platform_and_box(false, Mp, m, a), a);
  ContactData cd(cm);
  Eigen::VectorXd q(8), v = Eigen::VectorXd::Zero(7);
  q << 0.4, box_q({0, 0, 0.4 + a});
  v[0] = up;
  v[3] = down;
  const Eigen::VectorXd after = contact_impulse(cm, cd, q, v, std::vector<ContactMode>(4, ContactMode::Stick));
  const double common = (Mp * up + m * down) / (Mp + m);  // no impulse on the free lift: momentum kept
  CHECK(after[0] == Approx(common).epsilon(1e-12));
  CHECK(after[3] == Approx(common).epsilon(1e-12));
  CHECK(cd.normal_force.sum() == Approx(m * (common - down)).epsilon(1e-12));
  contact_gaps(cm, cd, q, after);
  CHECK(cd.velocity.cwiseAbs().maxCoeff() < 1e-12);  // no motion relative to the platform
}

TEST_CASE("contact on a link: compliant contact presses the platform with the box's weight", "[contact][surface]") {
  const double Mp = 3.0, m = 2.0, a = 0.1, k = 1e7;
  ContactModel cm = box_on_platform(platform_and_box(false, Mp, m, a), a);
  for (auto& c : cm.contacts) {
    c.stiffness = k;
    c.dissipation = 2.0;
  }
  Eigen::VectorXd q0(8), v0 = Eigen::VectorXd::Zero(7);
  q0 << 0.4, box_q({0, 0, 0.4 + a});
  // the lift's force carries both: the platform sinks under the box by nothing, the box into it by Hertz
  struct Lift : Controller {
    double F;
    explicit Lift(double f) : F(f) {}
    void compute(double, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) override {
      u = Eigen::VectorXd::Zero(7);
      u[0] = F;
    }
  } lift((Mp + m) * kG);
  const SimulationResult res = simulate(cm, q0, v0, times(1.0, 3), &lift, compliant_cvode(1e-9, 1e-11));
  const double d = std::pow(m * kG / 4 / k, 2.0 / 3.0);
  CHECK(res.q(2, 3) - res.q(2, 0) == Approx(a - d).epsilon(1e-6));
  for (int c = 0; c < 4; ++c) CHECK(res.normal_force(2, c) == Approx(m * kG / 4).epsilon(1e-5));
  CHECK(std::abs(res.v(2, 0)) < 1e-6);
}

TEST_CASE("contact on a link: a missing surface, a link touching itself and a flat contact on a link are refused",
          "[contact][surface]") {
  ContactModel cm(platform_and_box(false, 3.0, 2.0, 0.1));
  Contact c = point_contact("c", {0, 0, -0.1});
  c.surface = "nowhere";
  CHECK_THROWS_WITH(cm.add_contact(c), Contains("add_contact('c')") && Contains("no frame named 'nowhere'"));
  c.surface = "box";
  CHECK_THROWS_WITH(cm.add_contact(c), Contains("on the contact's own link") && Contains("'base'"));
  c.surface = "platform";
  c.type = ContactType::Flat;
  CHECK_THROWS_WITH(cm.add_contact(c), Contains("flat contact takes a world plane"));
}

TEST_CASE("contact: a grazing landing releases no loaded contact, a real impact may", "[contact]") {
  // a box standing on its four bottom corners touches a wall with a point high on its side: the side
  // impulse tips it, so the far corners' impulses pull
  const double m = 2.0, a = 0.1;
  ContactModel cm(free_box(m, a, a, a));
  int k = 0;
  for (double x : {-a, a})
    for (double y : {-a, a}) cm.add_contact(point_contact("corner" + std::to_string(k++), {x, y, -a}, 1.0));
  const int side = cm.add_contact(point_contact("side", {a, 0, a}, 0.0, 0.0, -Eigen::Vector3d::UnitX(), -a));
  ContactData cd(cm);
  const Eigen::VectorXd q = box_q({0, 0, a});
  ContactOptions opt;
  opt.rest_speed = 1e-5;
  for (double speed : {1e-6, 0.5}) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(6);
    v[0] = speed;  // toward the wall: the side point is on it (x = a)
    std::vector<ContactMode> modes(5, ContactMode::Stick);
    modes[static_cast<std::size_t>(side)] = ContactMode::Open;
    const auto changes = resolve_impact(cm, cd, q, v, modes, side, opt);
    REQUIRE(!changes.empty());
    CHECK(changes[0].contact == side);
    int released = 0;
    for (int c = 0; c < 4; ++c) released += modes[static_cast<std::size_t>(c)] == ContactMode::Open;
    if (speed < opt.rest_speed)
      CHECK(released == 0);  // grazing: the corners carry the box's weight; the impulse cannot unload them
    else
      CHECK(released > 0);  // a real impact at the top kicks the box back: its corners' impulses pull, they leave
    contact_gaps(cm, cd, q, cd.v_after);
    CHECK(std::abs(cd.velocity(side, 2)) < 1e-12);  // the side point stopped at the wall
  }
}

TEST_CASE("contact: the acceleration response to generalized forces is the difference of two solves",
          "[contact]") {
  // four corners (redundant rows: the pseudo-inverse path) and one sliding corner (the J != Jf path)
  const double m = 2.0, a = 0.2, b = 0.1, c = 0.05;
  ContactModel cm(free_box(m, a, b, c));
  int k = 0;
  for (double x : {-a, a})
    for (double y : {-b, b}) cm.add_contact(point_contact("c" + std::to_string(k++), {x, y, -c}, 0.5));
  ContactData cd(cm);
  const Eigen::VectorXd q = box_q({0, 0, c});
  Eigen::VectorXd v = Eigen::VectorXd::Zero(6);
  v[0] = 0.3;
  Eigen::MatrixXd X(6, 3);
  X << 1, 0, 0.3, 0, 2, 0, 0.5, 0, 1, 0, 0, 0.2, 0.1, 0.4, 0, 0, 0, 1;
  const Eigen::VectorXd tau = (Eigen::VectorXd(6) << 0.1, -0.2, 3.0, 0.0, 0.1, 0.0).finished();
  using Mo = ContactMode;
  for (const auto& modes : {std::vector<Mo>(4, Mo::Stick), std::vector<Mo>{Mo::Slide, Mo::Slide, Mo::Slide, Mo::Slide},
                            std::vector<Mo>(4, Mo::Open)}) {
    const Eigen::VectorXd a0 = contact_forward_dynamics(cm, cd, q, v, tau, modes);
    const Eigen::VectorXd lambda0 = cd.lambda;
    const Eigen::MatrixXd R = contact_acceleration_response(cm, cd, X);
    CHECK((cd.lambda - lambda0).norm() == 0.0);  // cd's solution left as it was
    CHECK((cd.ddq - a0).norm() == 0.0);
    for (Eigen::Index j = 0; j < X.cols(); ++j) {
      const Eigen::VectorXd a1 = contact_forward_dynamics(cm, cd, q, v, tau + X.col(j), modes);
      CHECK((a1 - a0 - R.col(j)).norm() < 1e-12 * (1 + a1.norm()));
    }
  }
  CHECK_THROWS_WITH(contact_acceleration_response(cm, cd, Eigen::MatrixXd::Zero(5, 1)), Contains("nv x k"));
}
