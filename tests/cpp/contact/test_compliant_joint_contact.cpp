// Contact on a robot with compliant joints (ContactModel(CompliantModel)) against closed forms: a
// body on a slider lands through the translational spring of a compliant joint on a foot; the
// plastic impact stops the foot alone, the body then rides the damped spring (a damped oscillator
// whose spring force is the ground force) until that force reaches zero and the robot lifts off.
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>

#include <cmath>

#include "test_models.hpp"

using namespace flexdyn;
using Catch::Matchers::Contains;

namespace {

constexpr double kBody = 4.0, kFoot = 0.5;      // kg
constexpr double kLeg = 0.10, kSole = 0.05;      // m: joint below the body, sole below the joint
constexpr double kSpring = 1e4, kZeta = 0.1;     // N/m, damping ratio of the body on the spring

/// The rigid robot: a vertical slider carrying the body, the ankle (revolute about y) carrying the
/// foot, its centre of mass at the joint; the frames "body" and "foot".
Model slider_leg() {
  Model m;
  m.name = "slider_leg";
  const int s = m.add_joint(0, JointModelTpl<double>::make(JointType::Prismatic, Eigen::Vector3d::UnitZ()), SE3(),
                            "slider");
  m.append_body(s, Inertia(kBody, Eigen::Vector3d::Zero(), 0.02 * Eigen::Matrix3d::Identity()));
  const int a = m.add_joint(s, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitY()),
                            SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -kLeg)), "ankle");
  m.append_body(a, Inertia(kFoot, Eigen::Vector3d::Zero(), 1e-3 * Eigen::Matrix3d::Identity()));
  for (const auto& [name, joint] : {std::pair<const char*, int>{"body", s}, {"foot", a}}) {
    FrameTpl<double> f;
    f.name = name;
    f.parent_joint = joint;
    f.type = FrameType::Body;
    m.add_frame(f);
  }
  m.gravity.setZero();
  return m;
}

/// The ankle compliant (translational spring kSpring, damping for kZeta on the body), passive or
/// gear-driven (a rotor, gear spring k_gear).
CompliantModel compliant_leg(double gravity, DriveType drive = DriveType::Passive) {
  Model rigid = slider_leg();
  rigid.gravity.setZero();
  rigid.gravity[2] = -gravity;
  const double c = 2 * kZeta * std::sqrt(kSpring * kBody);
  CompliantJointParams p = CompliantJointParams::isotropic(kSpring, c, 200.0, 0.5);
  p.drive = drive;
  if (drive == DriveType::Gear) {
    p.rotor_inertia = 1e-4 * Eigen::Matrix3d::Identity();
    p.gear_ratio = 10;
    p.kp = 5;
    p.kv = 0.05;
  }
  std::vector<bool> compliant = {false, false, true};
  std::vector<CompliantJointParams> params(3);  // the slider: no PD gains
  params[2] = p;
  return CompliantModel(rigid, compliant, params);
}

ContactModel on_ground(const CompliantModel& cm) {
  ContactModel m(cm);
  Contact c;
  c.name = "sole";
  c.frame = "foot";
  c.point = Eigen::Vector3d(0, 0, -kSole);
  c.friction = 1.0;
  m.add_contact(c);
  return m;
}

SimulationOptions tight() { return flexdyn_test::tight_cvode(); }

}  // namespace

TEST_CASE("compliant-jointed contact: a landing stops the foot alone, the body rides the joint spring and lifts off",
          "[contact][compliant_joints]") {
  const CompliantModel cm = compliant_leg(0.0);
  const ContactModel m = on_ground(cm);
  REQUIRE(m.nu() == 2);
  REQUIRE(m.nv() == 7);  // slider, and the foot's free-flyer (passive ankle: no rotor)
  const double v0 = 1.0, z0 = kLeg + kSole;  // the sole touches the ground at t = 0, falling at v0
  const Eigen::VectorXd qr = (Eigen::VectorXd(2) << z0, 0.0).finished();
  const Eigen::VectorXd vr = (Eigen::VectorXd(2) << -v0, 0.0).finished();
  const Eigen::VectorXd q0 = cm.undeformed_configuration(qr), w0 = cm.undeformed_velocity(qr, vr);
  const double wn = std::sqrt(kSpring / kBody), wd = wn * std::sqrt(1 - kZeta * kZeta);
  const double c = 2 * kZeta * std::sqrt(kSpring * kBody);
  // the body's compression s(t) = v0/wd e^(-zeta wn t) sin(wd t), the ground force k s + c s_dot,
  // zero again at wd t = pi - atan(c wd / (k - c zeta wn))
  const auto s = [&](double t) { return v0 / wd * std::exp(-kZeta * wn * t) * std::sin(wd * t); };
  const auto s_dot = [&](double t) {
    return v0 * std::exp(-kZeta * wn * t) * (std::cos(wd * t) - kZeta * wn / wd * std::sin(wd * t));
  };
  const double t_lift = (M_PI - std::atan(c * wd / (kSpring - c * kZeta * wn))) / wd;
  const Eigen::VectorXd t_out = Eigen::VectorXd::LinSpaced(201, 0.0, 0.1);
  const SimulationResult res = simulate(m, q0, w0, t_out, nullptr, tight());

  // touchdown and lift-off only: the friction root reaching zero with the normal force (no tangential
  // force on a vertical landing) must not hold the foot down sliding
  REQUIRE(res.events.size() == 2);
  const SimulationEvent& land = res.events[0];
  CHECK(land.kind == SimulationEvent::Kind::Touchdown);
  CHECK(land.t == 0.0);
  // the impulse stops the foot's mass only: m_f v0, and the body keeps falling at v0
  CHECK(land.normal_impulse == Approx(kFoot * v0).epsilon(1e-9));
  CHECK(land.v_after[0] == Approx(-v0).epsilon(1e-12));
  const SimulationEvent& lift = res.events[1];
  CHECK(lift.kind == SimulationEvent::Kind::LiftOff);
  CHECK(lift.contact_name == "sole");
  CHECK(lift.t == Approx(t_lift).epsilon(1e-7));
  for (Eigen::Index i = 1; i < t_out.size() && t_out[i] < t_lift - 1e-3; ++i) {
    const double t = t_out[i];
    CHECK(res.q(i, 0) == Approx(z0 - s(t)).margin(1e-9));
    CHECK(res.normal_force(i, 0) == Approx(kSpring * s(t) + c * s_dot(t)).margin(1e-5));
    CHECK(res.contact_mode(i, 0) == 1);
  }
  // after lift-off the two bodies fly: the momentum the spring gave back, M s_dot at t_lift upward
  const Eigen::Index last = t_out.size() - 1;
  REQUIRE(t_out[last] > t_lift);
  CHECK(res.contact_mode(last, 0) == 0);
  Data d(m.robot);
  const Eigen::VectorXd q = res.q.row(last).transpose(), w = res.v.row(last).transpose();
  const Eigen::VectorXd p = crba(m.robot, d, q) * w;  // generalized momentum; p[0]: the slider's (vertical)
  CHECK(p[0] == Approx(-kBody * s_dot(t_lift)).epsilon(1e-7));
  CHECK(-s_dot(t_lift) > 0.5 * v0);  // the robot bounces: a joint spring gives back what a rigid leg loses
}

TEST_CASE("compliant-jointed contact: standing, the ground carries the weight and the joint spring sags by M g / k",
          "[contact][compliant_joints]") {
  const double g = 9.81;
  const CompliantModel cm = compliant_leg(g);
  const ContactModel m = on_ground(cm);
  const Eigen::VectorXd qr = (Eigen::VectorXd(2) << kLeg + kSole, 0.0).finished();
  const Eigen::VectorXd q0 = cm.undeformed_configuration(qr), w0 = Eigen::VectorXd::Zero(m.nv());
  const Eigen::VectorXd t_out = Eigen::VectorXd::LinSpaced(3, 0.0, 3.0);
  SECTION("rigid contact") {
    const SimulationResult res = simulate(m, q0, w0, t_out, nullptr, tight());
    CHECK(res.normal_force(2, 0) == Approx((kBody + kFoot) * g).epsilon(1e-6));
    CHECK(res.q(2, 0) == Approx(kLeg + kSole - kBody * g / kSpring).epsilon(1e-7));
    CHECK(res.events.empty());
  }
  SECTION("compliant contact") {
    ContactModel soft = m;
    soft.contacts[0].stiffness = 1e8;
    soft.contacts[0].dissipation = 1.0;
    SimulationOptions o = tight();
    o.contact_model = SimulationOptions::ContactFormulation::Compliant;
    const SimulationResult res = simulate(soft, q0, w0, t_out, nullptr, o);
    const double sink = std::pow((kBody + kFoot) * g / 1e8, 2.0 / 3.0);  // Hertz: k d^1.5 = weight
    CHECK(res.normal_force(2, 0) == Approx((kBody + kFoot) * g).epsilon(1e-6));
    CHECK(res.q(2, 0) == Approx(kLeg + kSole - kBody * g / kSpring - sink).epsilon(1e-7));
  }
}

TEST_CASE("compliant-jointed contact: the motors' PDController drives it, inputs and controllers are checked",
          "[contact][compliant_joints]") {
  const CompliantModel cm = compliant_leg(9.81, DriveType::Gear);
  const ContactModel m = on_ground(cm);
  REQUIRE(m.nu() == 2);
  REQUIRE(m.nv() == 8);  // slider, the ankle's rotor and the foot's free-flyer
  const Eigen::VectorXd qr = (Eigen::VectorXd(2) << kLeg + kSole, 0.0).finished();
  const Eigen::VectorXd q0 = cm.undeformed_configuration(qr), w0 = Eigen::VectorXd::Zero(m.nv());
  const Eigen::VectorXd t_out = Eigen::VectorXd::LinSpaced(3, 0.0, 0.5);
  // the motors hold (slider 0, ankle 0.1 rad): the slider has no gains, the ankle's rotor is driven
  const Eigen::VectorXd target = (Eigen::VectorXd(2) << 0.0, 0.1).finished();
  auto hold = std::make_shared<PointToPointTrajectory>(target, target, 1.0, AccelerationProfile::SecondDegree);
  PDController pd(*m.compliance, hold);
  const SimulationResult res = simulate(m, q0, w0, t_out, &pd, tight());
  REQUIRE(res.u.cols() == 2);
  for (Eigen::Index i = 0; i < t_out.size(); ++i) {
    // the recorded inputs are the PD law of the rotor's state (augmented q[1], v[1]: theta = N q_m)
    const double theta = res.q(i, 1), theta_dot = res.v(i, 1), N = 10;
    CHECK(res.u(i, 0) == 0.0);
    CHECK(res.u(i, 1) == Approx(5 * N * (0.1 - theta / N) - 0.05 * N * theta_dot / N).margin(1e-12));
  }
  CHECK(res.q(2, 1) / 10 > 0.05);  // the rotor turned toward its target
  ContactData cd(m);
  const Eigen::VectorXd q = res.q.row(2).transpose(), w = res.v.row(2).transpose();
  const Eigen::VectorXd u = res.u.row(2).transpose();
  // the rotor's generalized force: the gear spring's reaction and the motor torque u
  const Eigen::VectorXd tau = contact_joint_forces(m, cd, q, w, u);
  REQUIRE(tau.size() == m.nv());
  const Eigen::VectorXd tau_free = contact_joint_forces(m, cd, q, w, Eigen::VectorXd::Zero(2));
  CHECK(tau[1] - tau_free[1] == Approx(u[1]).margin(1e-12));
  CHECK_THROWS_WITH(contact_joint_forces(m, cd, q, w, Eigen::VectorXd::Zero(3)),
                    Contains("the inputs u must have size 2") && Contains("motor inputs"));
  // a controller made for the compliant robot the user holds, not the contact model's own copy
  PDController other(cm, hold);
  CHECK_THROWS_WITH(simulate(m, q0, w0, t_out, &other, tight()), Contains("made for another model"));
  // output following runs on rigid constrained dynamics only
  CHECK_THROWS_WITH(OutputFollowingController(m, Eigen::MatrixXd::Identity(8, 1), {}, Eigen::VectorXd::Ones(1),
                                              Eigen::VectorXd::Ones(1)),
                    Contains("compliant joints"));
}
