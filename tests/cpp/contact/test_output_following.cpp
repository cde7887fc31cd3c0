// Output-following control through the constrained dynamics (contact/output_following.hpp) and
// impacts with locked joints (ContactModel::lock_at_impact), against closed forms: exact tracking
// from a consistent start, the critically damped error e(t) = e0 (1 + w t) exp(-w t) from an
// inconsistent one, and the impact of a robot whose joints are locked as the impact of one rigid
// body (angular momentum about the landing point); and the refusals.
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>

#include <cmath>
#include <memory>

#include "test_models.hpp"

using namespace flexdyn;
using flexdyn_test::add_body_frame;
using flexdyn_test::ground_point;
using Catch::Matchers::Contains;

namespace {

constexpr double kG = 9.81;
constexpr int kPitch = 2, kHip = 3;  // dofs: base x, base z, base pitch (the leg's angle), hip

/// A planar stander: the base (x, z prismatic, pitch about y) at the hip carries the leg (mass m1,
/// centre 0.5 m below the hip, foot point 1 m below: contact "foot" on the ground z = 0), the hip
/// joint (revolute about y) the torso (m2, centre 0.4 m above the hip).
ContactModel stander(double m1 = 4.0, double m2 = 8.0, double mu = 2.0) {
  Model model;
  model.name = "stander";
  auto axis_joint = [&](int parent, JointType t, const Eigen::Vector3d& a, const std::string& name) {
    return model.add_joint(parent, JointModelTpl<double>::make(t, a), SE3(), name);
  };
  const int jx = axis_joint(0, JointType::Prismatic, Eigen::Vector3d::UnitX(), "base_x");
  const int jz = axis_joint(jx, JointType::Prismatic, Eigen::Vector3d::UnitZ(), "base_z");
  const int jp = axis_joint(jz, JointType::Revolute, Eigen::Vector3d::UnitY(), "base_pitch");
  model.append_body(jp, Inertia(m1, Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d(0.3, 0.3, 0.01).asDiagonal()));
  const int jh = axis_joint(jp, JointType::Revolute, Eigen::Vector3d::UnitY(), "hip");
  model.append_body(jh, Inertia(m2, Eigen::Vector3d(0, 0, 0.4), Eigen::Vector3d(0.5, 0.4, 0.1).asDiagonal()));
  add_body_frame(model, "leg", jp);
  add_body_frame(model, "torso", jh);
  model.gravity.head<3>() = Eigen::Vector3d(0, 0, -kG);
  ContactModel cm(model);
  cm.add_contact(ground_point("foot", "leg", Eigen::Vector3d(0, 0, -1), mu));
  return cm;
}

/// q with the foot at (x_foot, height), the leg at angle phi from the vertical, the hip at psi.
Eigen::VectorXd stander_q(double phi, double psi, double height = 0.0, double x_foot = 0.0) {
  Eigen::VectorXd q(4);
  q << x_foot + std::sin(phi), height + std::cos(phi), phi, psi;
  return q;
}

/// v of the stander turning rigidly at w about its foot (at the origin), the hip at rate psi_dot.
Eigen::VectorXd rigid_v(const Eigen::VectorXd& q, double w, double psi_dot) {
  Eigen::VectorXd v(4);
  v << w * q[1], -w * q[0], w, psi_dot;
  return v;
}

std::shared_ptr<OutputFollowingController> hip_controller(const ContactModel& cm, double y0, double y1, double T,
                                                           double kp, double kd) {
  OutputPhase ph;
  ph.name = "stance";
  ph.stance = {"foot"};
  ph.C = Eigen::MatrixXd::Zero(1, 4);
  ph.C(0, kHip) = 1;
  ph.desired = std::make_shared<PointToPointTrajectory>(Eigen::VectorXd::Constant(1, y0), Eigen::VectorXd::Constant(1, y1),
                                                        T, AccelerationProfile::SecondDegree);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(4, 1);
  S(kHip, 0) = 1;
  return std::make_shared<OutputFollowingController>(cm, S, std::vector<OutputPhase>{ph}, Eigen::VectorXd::Constant(1, kp),
                                                     Eigen::VectorXd::Constant(1, kd));
}

SimulationOptions tight() { return flexdyn_test::tight_cvode(1e-11); }

/// Angular momentum (about +y) of the stander about the world point P, from the engine's kinematics.
double angular_momentum_about(const ContactModel& cm, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                              const Eigen::Vector3d& P) {
  Data d(cm.robot);
  forward_kinematics(cm.robot, d, q, v);
  double H = 0;
  for (int i = 1; i < cm.robot.njoints; ++i) {
    const auto& I = cm.robot.inertias[static_cast<std::size_t>(i)];
    if (I.mass == 0) continue;
    const SE3& X = d.oMi[static_cast<std::size_t>(i)];
    const Eigen::Vector3d w_local = d.v[static_cast<std::size_t>(i)].tail<3>();
    const Eigen::Vector3d c = X.R * I.com + X.p;
    const Eigen::Vector3d cdot = X.R * (d.v[static_cast<std::size_t>(i)].head<3>() + w_local.cross(I.com));
    H += (I.mass * (c - P).cross(cdot) + X.R * (I.I_c * w_local)).y();
  }
  return H;
}

/// Its rotational inertia (about +y) about P, every joint locked.
double inertia_about(const ContactModel& cm, const Eigen::VectorXd& q, const Eigen::Vector3d& P) {
  Data d(cm.robot);
  forward_kinematics(cm.robot, d, q);
  double J = 0;
  for (int i = 1; i < cm.robot.njoints; ++i) {
    const auto& I = cm.robot.inertias[static_cast<std::size_t>(i)];
    if (I.mass == 0) continue;
    const SE3& X = d.oMi[static_cast<std::size_t>(i)];
    const Eigen::Vector3d r = X.R * I.com + X.p - P;
    J += (X.R * I.I_c * X.R.transpose())(1, 1) + I.mass * (r.x() * r.x() + r.z() * r.z());
  }
  return J;
}

/// The stander on a planar base (x, -z translations, pitch about y: nq 5, nv 4 with the hip), for
/// outputs on a planar joint's angle and a moment on the base (a sole's, seed 003 §3.2.3).
ContactModel planar_stander() {
  Model model;
  model.name = "planar_stander";
  const int jb = model.add_joint(0, JointModelTpl<double>::make(JointType::Planar, Eigen::Vector3d::UnitY()), SE3(), "base");
  model.append_body(jb, Inertia(4.0, Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d(0.3, 0.3, 0.01).asDiagonal()));
  const int jh = model.add_joint(jb, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitY()), SE3(), "hip");
  model.append_body(jh, Inertia(8.0, Eigen::Vector3d(0, 0, 0.4), Eigen::Vector3d(0.5, 0.4, 0.1).asDiagonal()));
  add_body_frame(model, "leg", jb);
  model.gravity.head<3>() = Eigen::Vector3d(0, 0, -kG);
  ContactModel cm(model);
  cm.add_contact(ground_point("foot", "leg", Eigen::Vector3d(0, 0, -1), 2.0));
  return cm;
}

/// Its q with the foot at (0, height), the leg pitched by phi, the hip at psi (the base's second
/// translation runs along -z: y x x).
Eigen::VectorXd planar_stander_q(double phi, double psi, double height = 0.0) {
  Eigen::VectorXd q(5);
  q << std::sin(phi), -(height + std::cos(phi)), std::cos(phi), std::sin(phi), psi;
  return q;
}

/// World centre of mass.
Eigen::Vector3d centre_of_mass(const ContactModel& cm, const Eigen::VectorXd& q) {
  Data d(cm.robot);
  forward_kinematics(cm.robot, d, q);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double m = 0;
  for (int i = 1; i < cm.robot.njoints; ++i) {
    const auto& I = cm.robot.inertias[static_cast<std::size_t>(i)];
    const SE3& X = d.oMi[static_cast<std::size_t>(i)];
    c += I.mass * (X.R * I.com + X.p);
    m += I.mass;
  }
  return c / m;
}

}  // namespace

TEST_CASE("output following: from a start on the trajectory the output follows it exactly", "[contact][control]") {
  const ContactModel cm = stander();
  auto ctrl = hip_controller(cm, 0.1, 0.4, 0.3, 100, 20);
  const Eigen::VectorXd q0 = stander_q(0.05, 0.1), v0 = Eigen::VectorXd::Zero(4);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(41, 0.0, 0.4);
  const SimulationResult res = simulate(cm, q0, v0, t, ctrl.get(), tight());
  REQUIRE(res.events.empty());  // the foot sticks throughout (else the test would not test tracking)
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    REQUIRE(res.contact_mode(i, 0) == static_cast<int>(ContactMode::Stick));
    REQUIRE(res.normal_force(i, 0) > 0);
    const TrajectoryPoint p = (*ctrl->phases()[0].desired)(t[i]);
    CHECK(res.q(i, kHip) == Approx(p.q[0]).margin(1e-8));
    CHECK(res.v(i, kHip) == Approx(p.qd[0]).margin(1e-7));
  }
  CHECK(res.q(t.size() - 1, kPitch) != Approx(q0[kPitch]).margin(1e-3));  // the unactuated leg fell meanwhile
}

TEST_CASE("output following: an initial error decays as e0 (1 + w t) exp(-w t) (K_P = w^2, K_D = 2 w)", "[contact][control]") {
  const ContactModel cm = stander();
  const double w = 12.0, e0 = 0.02;
  auto ctrl = hip_controller(cm, 0.1, 0.1, 1.0, w * w, 2 * w);  // y_d = 0.1 throughout
  const Eigen::VectorXd q0 = stander_q(0.03, 0.1 + e0), v0 = Eigen::VectorXd::Zero(4);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(31, 0.0, 0.3);
  const SimulationResult res = simulate(cm, q0, v0, t, ctrl.get(), tight());
  REQUIRE(res.events.empty());
  for (Eigen::Index i = 0; i < t.size(); ++i)
    CHECK(res.q(i, kHip) - 0.1 == Approx(e0 * (1 + w * t[i]) * std::exp(-w * t[i])).margin(1e-8));
}

TEST_CASE("output following: a phase drives only its inputs, a planar base's angle is an output", "[contact][control]") {
  const ContactModel cm = planar_stander();
  constexpr int kBasePitch = 2;
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(4, 2);
  S(kHip, 0) = 1;         // the hip torque
  S(kBasePitch, 1) = 1;   // a moment on the leg, reacted by the ground (a sole's)
  auto p2p = [](double a, double b, double T) {
    return std::make_shared<PointToPointTrajectory>(Eigen::VectorXd::Constant(1, a), Eigen::VectorXd::Constant(1, b), T,
                                                    AccelerationProfile::SecondDegree);
  };
  OutputPhase stance;
  stance.name = "stance";
  stance.stance = {"foot"};
  stance.C = Eigen::MatrixXd::Zero(2, 4);
  stance.C(0, kHip) = stance.C(1, kBasePitch) = 1;
  stance.desired = std::make_shared<StackedTrajectory>(
      std::vector<std::shared_ptr<const Trajectory>>{p2p(0.1, 0.4, 0.3), p2p(0.05, 0.3, 0.3)});
  OutputPhase flight;
  flight.name = "flight";
  flight.inputs = {0};
  flight.C = Eigen::MatrixXd::Zero(1, 4);
  flight.C(0, kHip) = 1;
  flight.desired = p2p(0.1, 0.9, 0.3);
  const Eigen::VectorXd g = Eigen::VectorXd::Constant(2, 100.0), d = Eigen::VectorXd::Constant(2, 20.0);
  auto ctrl = std::make_shared<OutputFollowingController>(cm, S, std::vector<OutputPhase>{stance, flight}, g, d);

  SECTION("on the ground both outputs follow exactly, the leg's angle read from its (cos, sin)") {
    const Eigen::VectorXd q0 = planar_stander_q(0.05, 0.1), v0 = Eigen::VectorXd::Zero(4);
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(31, 0.0, 0.3);
    const SimulationResult res = simulate(cm, q0, v0, t, ctrl.get(), tight());
    REQUIRE(res.events.empty());
    for (Eigen::Index i = 0; i < t.size(); ++i) {
      REQUIRE(res.contact_mode(i, 0) == static_cast<int>(ContactMode::Stick));
      const TrajectoryPoint p = (*ctrl->phases()[0].desired)(t[i]);
      CHECK(res.q(i, 4) == Approx(p.q[0]).margin(1e-8));
      CHECK(std::atan2(res.q(i, 3), res.q(i, 2)) == Approx(p.q[1]).margin(1e-8));
    }
  }
  SECTION("in flight the undriven moment is 0: the angular momentum about the centre of mass is kept") {
    const Eigen::VectorXd q0 = planar_stander_q(0.05, 0.1, 0.5);
    const Eigen::VectorXd v0 = (Eigen::VectorXd(4) << 0.3, 0.0, 0.7, -0.2).finished();
    ctrl->set_modes(0.0, {ContactMode::Open});
    Eigen::VectorXd u;
    ctrl->compute(0.0, q0, v0, u);
    CHECK(u[kBasePitch] == 0.0);
    CHECK(std::abs(u[kHip]) > 0.1);  // the hip is driven
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(21, 0.0, 0.2);
    const SimulationResult res = simulate(cm, q0, v0, t, ctrl.get(), tight());
    REQUIRE(res.events.empty());  // the foot stays in the air
    const double H0 = angular_momentum_about(cm, q0, v0, centre_of_mass(cm, q0));
    for (Eigen::Index i = 0; i < t.size(); ++i) {
      const Eigen::VectorXd q = res.q.row(i).transpose(), v = res.v.row(i).transpose();
      CHECK(angular_momentum_about(cm, q, v, centre_of_mass(cm, q)) == Approx(H0).margin(1e-8));
      // the hip's error from its rate -0.2 at the start: e = -0.2 t exp(-10 t) (K_P = 100, K_D = 20)
      const double e = -0.2 * t[i] * std::exp(-10 * t[i]);
      CHECK(res.q(i, 4) - (*flight.desired)(t[i]).q[0] == Approx(e).margin(1e-8));
    }
    CHECK(res.q(t.size() - 1, 4) - q0[4] > 0.5);  // the hip did move
  }
  SECTION("a prescribed moment on the leg: the hip still follows exactly, dH/dt about the foot = M + M g x_c") {
    OutputPhase hip_only = stance;
    hip_only.inputs = {0};
    hip_only.C = Eigen::MatrixXd::Zero(1, 4);
    hip_only.C(0, kHip) = 1;
    hip_only.desired = p2p(0.1, 0.4, 0.3);
    const double M = -6.0;
    hip_only.prescribed = std::make_shared<PointToPointTrajectory>(Eigen::VectorXd::Constant(1, M),
                                                                   Eigen::VectorXd::Constant(1, M), 1.0,
                                                                   AccelerationProfile::SecondDegree);
    OutputFollowingController c(cm, S, {hip_only}, g, d);
    const Eigen::VectorXd q0 = planar_stander_q(0.05, 0.1), v0 = Eigen::VectorXd::Zero(4);
    c.set_modes(0.0, {ContactMode::Stick});
    Eigen::VectorXd u;
    c.compute(0.0, q0, v0, u);
    CHECK(u[kBasePitch] == M);
    const double dt = 1e-3;
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(301, 0.0, 300 * dt);
    const SimulationResult res = simulate(cm, q0, v0, t, &c, tight());
    REQUIRE(res.events.empty());
    const Eigen::Vector3d foot = Eigen::Vector3d::Zero();
    double worst = 0;
    for (Eigen::Index i = 1; i + 1 < t.size(); ++i) {
      REQUIRE(res.contact_mode(i, 0) == static_cast<int>(ContactMode::Stick));
      CHECK(res.q(i, 4) == Approx((*hip_only.desired)(t[i]).q[0]).margin(1e-8));
      auto H = [&](Eigen::Index k) {
        return angular_momentum_about(cm, res.q.row(k).transpose(), res.v.row(k).transpose(), foot);
      };
      const double dH = (H(i + 1) - H(i - 1)) / (2 * dt);
      const double expected = M + 12.0 * kG * centre_of_mass(cm, res.q.row(i).transpose()).x();
      worst = std::max(worst, std::abs(dH - expected));
    }
    CHECK(worst < 1e-3);
    CHECK(std::abs(std::atan2(res.q(300, 3), res.q(300, 2)) - 0.05) > 0.05);  // the moment turned the leg
  }
  SECTION("bad inputs and outputs without a coordinate are refused, naming the phase") {
    OutputPhase wrong = flight;
    wrong.prescribed = flight.desired;
    wrong.inputs = {0, 1};
    wrong.C = Eigen::MatrixXd::Zero(2, 4);
    wrong.C(0, kHip) = wrong.C(1, kBasePitch) = 1;
    wrong.desired = stance.desired;
    CHECK_THROWS_WITH(OutputFollowingController(cm, S, {stance, wrong}, g, d),
                      Contains("phase 'flight'") && Contains("must have 0 entries"));
    OutputPhase bad = flight;
    bad.inputs = {1, 0};
    CHECK_THROWS_WITH(OutputFollowingController(cm, S, {stance, bad}, g, d),
                      Contains("phase 'flight'") && Contains("ascending"));
    bad.inputs = {2};
    CHECK_THROWS_WITH(OutputFollowingController(cm, S, {stance, bad}, g, d), Contains("[0, 2)"));
    bad.inputs = {0, 1};
    CHECK_THROWS_WITH(OutputFollowingController(cm, S, {stance, bad}, g, d), Contains("2 x 4"));
    bad = flight;
    bad.C(0, kHip) = 0;
    bad.C(0, 0) = 1;  // the base's translation: no coordinate
    CHECK_THROWS_WITH(OutputFollowingController(cm, S, {stance, bad}, g, d),
                      Contains("dof 0") && Contains("no joint coordinate"));
  }
}

TEST_CASE("impacts with locked joints: the robot lands as one rigid body about its foot", "[contact][impact]") {
  ContactModel cm = stander();
  const Eigen::VectorXd q = stander_q(0.2, -0.3);  // the foot on the ground, arriving
  Eigen::VectorXd v(4);
  v << 0.8, -1.5, 0.6, 0.9;
  const Eigen::Vector3d P(0, 0, 0);
  ContactData cd(cm);
  const std::vector<ContactMode> stick{ContactMode::Stick};
  const Eigen::VectorXd free_after = contact_impulse(cm, cd, q, v, stick);
  CHECK(std::abs(free_after[kHip] - v[kHip]) > 0.1);  // a free hip's rate jumps
  cm.lock_at_impact("hip");
  REQUIRE(cm.impact_locked_dofs == std::vector<int>{kHip});
  ContactData cd2(cm);
  const Eigen::VectorXd after = contact_impulse(cm, cd2, q, v, stick);
  CHECK(after[kHip] == Approx(v[kHip]).margin(1e-12));  // the locked hip keeps its rate
  // the foot stops; the angular momentum about it is kept (the foot's impulse passes through it, the
  // locking impulse is internal)
  contact_gaps(cm, cd2, q, after);
  CHECK(cd2.velocity.row(0).norm() < 1e-12);
  const double H = angular_momentum_about(cm, q, v, P);
  CHECK(angular_momentum_about(cm, q, after, P) == Approx(H).epsilon(1e-12));
  // with the hip moving at psi_dot, the rest turns about the foot: H = J_P w + (torso's share of psi_dot)
  const Eigen::VectorXd spin = rigid_v(q, 0.0, v[kHip]);
  const double w_closed = (H - angular_momentum_about(cm, q, spin, P)) / inertia_about(cm, q, P);
  CHECK(after[kPitch] == Approx(w_closed).epsilon(1e-12));
  const Eigen::VectorXd rigid = rigid_v(q, w_closed, v[kHip]);
  CHECK((after - rigid).norm() < 1e-12);
}

TEST_CASE("output following and locked impacts: bad input is refused with the culprit named", "[contact][control]") {
  ContactModel cm = stander();
  CHECK_THROWS_WITH(cm.lock_at_impact("knee"), Contains("no joint named 'knee'") && Contains("'hip'"));
  Model box;
  box.add_joint(0, JointModelTpl<double>::make(JointType::FreeFlyer, Eigen::Vector3d::UnitZ()), SE3(), "base");
  box.append_body(1, Inertia(1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()));
  ContactModel fcm(box);
  CHECK_THROWS_WITH(fcm.lock_at_impact("base"), Contains("floating base"));

  OutputPhase ph;
  ph.name = "stance";
  ph.stance = {"foot"};
  ph.C = Eigen::MatrixXd::Zero(1, 3);  // wrong size
  ph.desired = std::make_shared<PointToPointTrajectory>(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 1.0,
                                                        AccelerationProfile::SecondDegree);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(4, 1);
  S(kHip, 0) = 1;
  const Eigen::VectorXd g = Eigen::VectorXd::Ones(1);
  CHECK_THROWS_WITH(OutputFollowingController(cm, S, {ph}, g, g), Contains("phase 'stance'") && Contains("1 x 4"));
  ph.C = Eigen::MatrixXd::Zero(1, 4);
  ph.stance = {"heel"};
  CHECK_THROWS_WITH(OutputFollowingController(cm, S, {ph}, g, g), Contains("no contact named 'heel'"));
  ph.stance = {"foot"};
  CHECK_THROWS_WITH(OutputFollowingController(cm, S, {ph, ph}, g, g), Contains("same stance contacts"));
  CHECK_THROWS_WITH(OutputFollowingController(cm, S, {ph}, Eigen::VectorXd::Ones(2), g), Contains("K_P and K_D"));

  // in flight no phase applies: a SimulationError naming the closed contacts (none), not a crash
  auto ctrl = hip_controller(cm, 0.1, 0.4, 0.3, 100, 20);
  const Eigen::VectorXd q0 = stander_q(0.0, 0.1, 0.2), v0 = Eigen::VectorXd::Zero(4);
  CHECK_THROWS_WITH(simulate(cm, q0, v0, Eigen::VectorXd::LinSpaced(3, 0.0, 0.1), ctrl.get(), tight()),
                    Contains("no phase has the closed contacts {}"));
}

TEST_CASE("StackedTrajectory: the parts side by side, each on its own timing", "[simulation]") {
  auto a = std::make_shared<PointToPointTrajectory>(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 0.4,
                                                    AccelerationProfile::SecondDegree);
  auto b = std::make_shared<PointToPointTrajectory>(Eigen::Vector2d(1, 2), Eigen::Vector2d(0, 0), 0.3,
                                                    AccelerationProfile::BangBang);
  const StackedTrajectory s({a, b});
  REQUIRE(s.size() == 3);
  for (double t : {0.0, 0.1, 0.25, 0.35, 0.5}) {
    const TrajectoryPoint p = s(t), pa = (*a)(t), pb = (*b)(t);
    CHECK(p.q[0] == pa.q[0]);
    CHECK(p.qd.tail<2>() == pb.qd);
    CHECK(p.qdd.tail<2>() == pb.qdd);
  }
  CHECK_THROWS_WITH(StackedTrajectory({}), Contains("at least one"));
  CHECK_THROWS_WITH(StackedTrajectory({a, nullptr}), Contains("part 1"));
}
