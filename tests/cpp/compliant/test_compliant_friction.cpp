// Rotor and joint friction of the exact compliant model (issue 17; compliance/joint_compliance.hpp):
// the power balance with friction's share, the energy the friction takes along a trajectory, a
// closed-form spin-down, inverse/forward consistency, the tangent-space linearisation against
// central differences, and the refusals.
#include <catch2/catch.hpp>

#include "compliant_checks.hpp"
#include "test_models.hpp"

using namespace flexdyn;
using flexdyn_test::check_power_balance;
using flexdyn_test::random_state;

namespace {

CompliantJointParams geared(const FrictionLaw& rotor, const FrictionLaw& joint) {
  CompliantJointParams p;
  p.K_t = Eigen::Vector3d(400, 500, 600).asDiagonal();
  p.K_r = (Eigen::Matrix3d() << 50, 5, 2, 5, 40, 3, 2, 3, 60).finished();
  p.rotor_inertia = Eigen::Vector3d(0.02, 0.02, 0.03).asDiagonal();
  p.gear_ratio = 7.0;
  p.rotor_friction = rotor;
  p.joint_friction = joint;
  p.friction_epsilon = 0.05;
  return p;
}

struct Laws {
  const char* name;
  FrictionLaw rotor, joint;
};

std::vector<Laws> friction_laws() {
  return {{"coulomb + viscous", FrictionLaw::coulomb_viscous(0.3, 0.02), FrictionLaw::coulomb_viscous(0.5, 0.1)},
          {"rubber", FrictionLaw::rubber(0.4, 0.3, 0.44, 1.25), FrictionLaw::rubber(0.6, 0.3, 0.44, 1.25, 0.05)},
          {"stribeck", FrictionLaw::stribeck(0.2, 0.35, 0.1, 2, 0.01), FrictionLaw::stribeck(0.4, 0.7, 0.2, 1.5)}};
}

/// RK4 on (q, v, W) with W' = the friction's power: returns E(T) - E(0) + W(T).
double energy_books(const CompliantModel& cm, Eigen::VectorXd q, Eigen::VectorXd v, double h, int steps,
                    double* friction_work) {
  CompliantData cd(cm);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(cm.nu());
  auto f = [&](const Eigen::VectorXd& qq, const Eigen::VectorXd& vv, double& power) {
    power = compliant_energy(cm, cd, qq, vv, u).friction;
    return Eigen::VectorXd(compliant_forward_dynamics(cm, cd, qq, vv, u));
  };
  const double E0 = compliant_energy(cm, cd, q, v, u).total;
  double W = 0, p1, p2, p3, p4;
  for (int s = 0; s < steps; ++s) {
    const Eigen::VectorXd k1 = f(q, v, p1);
    const Eigen::VectorXd v2 = v + 0.5 * h * k1, k2 = f(integrate(cm.augmented, q, 0.5 * h * v), v2, p2);
    const Eigen::VectorXd v3 = v + 0.5 * h * k2, k3 = f(integrate(cm.augmented, q, 0.5 * h * v2), v3, p3);
    const Eigen::VectorXd v4 = v + h * k3, k4 = f(integrate(cm.augmented, q, h * v3), v4, p4);
    q = integrate(cm.augmented, q, h / 6 * (v + 2 * v2 + 2 * v3 + v4));
    v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    W += h / 6 * (p1 + 2 * p2 + 2 * p3 + p4);
  }
  *friction_work = W;
  return compliant_energy(cm, cd, q, v, u).total - E0 + W;
}

/// The inverse of integrate: xi with integrate(model, q0, xi) = q1 (revolute, prismatic and free
/// flyer joints; the free flyer's SE(3) logarithm, translation V(phi)^-1 R0^T (p1 - p0)).
Eigen::VectorXd difference(const Model& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1) {
  Eigen::VectorXd xi(model.nv);
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    if (jm.type != JointType::FreeFlyer) {
      REQUIRE((jm.type == JointType::Revolute || jm.type == JointType::Prismatic));
      xi[jm.idx_v] = q1[jm.idx_q] - q0[jm.idx_q];
      continue;
    }
    auto rotation = [&](const Eigen::VectorXd& q) {
      return Eigen::Quaterniond(q[jm.idx_q + 6], q[jm.idx_q + 3], q[jm.idx_q + 4], q[jm.idx_q + 5]).toRotationMatrix();
    };
    const Eigen::Matrix3d R0 = rotation(q0);
    const Eigen::Vector3d phi = so3_log<double>(R0.transpose() * rotation(q1));
    const double th = phi.norm();
    const Eigen::Matrix3d W = skew<double>(phi);
    // (1 - th sin th / (2 (1 - cos th))) / th^2, by its series where the closed form cancels
    const double c = th > 1e-2 ? (1 - th * std::sin(th) / (2 * (1 - std::cos(th)))) / (th * th)
                               : 1.0 / 12 + th * th / 720;
    const Eigen::Matrix3d V_inv = Eigen::Matrix3d::Identity() - 0.5 * W + c * W * W;
    xi.segment<3>(jm.idx_v) = V_inv * (R0.transpose() * (q1.segment<3>(jm.idx_q) - q0.segment<3>(jm.idx_q)));
    xi.segment<3>(jm.idx_v + 3) = phi;
  }
  return xi;
}

}  // namespace

TEST_CASE("rotor and joint friction: dE/dt = motor power - dissipation, friction's share >= 0", "[compliant][friction]") {
  for (const Laws& laws : friction_laws()) {
    const CompliantModel cm = flexdyn_test::all_compliant(flexdyn_test::random_revolute_chain(4, 31),
                                                          geared(laws.rotor, laws.joint));
    std::mt19937 rng(32);
    check_power_balance(cm, rng, 8, laws.name);
    for (int k = 0; k < 5; ++k) {
      Eigen::VectorXd q, v;
      random_state(cm, rng, q, v);
      CompliantData cd(cm);
      const CompliantEnergy e = compliant_energy(cm, cd, q, v, Eigen::VectorXd::Zero(cm.nu()));
      INFO(laws.name << ": friction power " << e.friction);
      CHECK(e.friction > 0);
      CHECK(e.dissipation >= e.friction);
      // friction changes the forces: the same state without it differs by the friction torques
      const CompliantModel plain = flexdyn_test::all_compliant(flexdyn_test::random_revolute_chain(4, 31),
                                                               geared(FrictionLaw::none(), FrictionLaw::none()));
      CompliantData pd(plain);
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(cm.nu());
      const Eigen::VectorXd diff = compliant_generalized_forces(cm, cd, q, v, zero) -
                                   compliant_generalized_forces(plain, pd, q, v, zero);
      for (int i = 1; i <= 4; ++i) {  // the rotor's entry is its friction torque at its speed
        const int iv = cm.augmented.joints[cm.rotor_joint[i]].idx_v;
        CHECK(diff[iv] == Approx(regularised_friction_torque(laws.rotor, v[iv], 0.05)).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE("direct-drive, passive and prismatic joints with bearing friction keep the power balance",
          "[compliant][friction]") {
  std::mt19937 rng0(40);
  Model rigid;
  for (int i = 1; i <= 4; ++i) {
    const Eigen::Vector3d axis = flexdyn_test::random_vector(3, rng0).normalized();
    rigid.add_joint(i - 1, JointModelTpl<double>::make(i == 3 ? JointType::Prismatic : JointType::Revolute, axis),
                    flexdyn_test::random_placement(rng0), "j" + std::to_string(i));
    rigid.append_body(i, flexdyn_test::random_inertia(rng0));
  }
  std::vector<CompliantJointParams> par(5);
  for (int i = 1; i <= 4; ++i) {
    const Eigen::Vector3d a = rigid.joints[i].axis;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a * a.transpose();
    par[i].K_t = Eigen::Vector3d(400, 500, 600).asDiagonal();
    par[i].K_r = 50.0 * P + 7.0 * a * a.transpose();
    par[i].joint_friction = FrictionLaw::stribeck(0.3, 0.5, 0.2, 2, 0.05);
    par[i].friction_epsilon = 0.05;
    par[i].drive = i % 2 ? DriveType::Direct : DriveType::Passive;
  }
  par[3] = geared(FrictionLaw::coulomb_viscous(0.1), FrictionLaw::coulomb_viscous(2.0, 0.5));  // the lead screw
  const CompliantModel cm(rigid, std::vector<bool>(5, true), par);
  std::mt19937 rng(41);
  check_power_balance(cm, rng, 8, "direct/passive/prismatic");
}

TEST_CASE("friction's work balances the energy along an undamped trajectory", "[compliant][friction][energy]") {
  const CompliantModel cm = flexdyn_test::all_compliant(
      flexdyn_test::random_revolute_chain(3, 33),
      geared(FrictionLaw::stribeck(0.2, 0.35, 0.3, 2, 0.01), FrictionLaw::rubber(0.5, 0.3, 0.44, 1.25)));
  std::mt19937 rng(34);
  Eigen::VectorXd q, v;
  random_state(cm, rng, q, v);
  double W = 0;
  const double books = energy_books(cm, q, v, 1e-4, 2000, &W);
  INFO("friction took " << W << " J in 0.2 s; E(T) - E(0) + W = " << books);
  CHECK(W > 0.01);
  CHECK(std::abs(books) < 1e-6 * W);
}

TEST_CASE("a link spinning on a bearing with Coulomb friction stops at t = I w0 / F_c", "[compliant][friction]") {
  // one passive compliant joint about z, the link's centre of mass on the axis, no gravity
  Model rigid;
  rigid.gravity.setZero();
  const int id = rigid.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()), SE3(), "spin");
  const double Izz = 0.05, F_c = 0.2, w0 = 3.0;
  rigid.append_body(id, Inertia(2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.08, 0.08, Izz).asDiagonal()));
  CompliantJointParams p = CompliantJointParams::isotropic(1e5, 10, 1e3, 1);
  p.drive = DriveType::Passive;
  p.joint_friction = FrictionLaw::coulomb_viscous(F_c);
  p.friction_epsilon = 1e-4;
  const CompliantModel cm(rigid, {false, true}, {CompliantJointParams(), p});
  Eigen::VectorXd q = cm.undeformed_configuration(Eigen::VectorXd::Zero(1));
  Eigen::VectorXd v = cm.undeformed_velocity(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, w0));
  const double t_stop = Izz * w0 / F_c;  // 0.75 s
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(4, 0.0, 0.9);
  SimulationOptions opt = flexdyn_test::tight_cvode(1e-9, 1e-11);
  const SimulationResult r = simulate(cm, q, v, t, nullptr, opt);
  const int iw = cm.augmented.joints[cm.link_joint[1]].idx_v + 5;
  for (int k = 0; k < t.size(); ++k) {
    const double expected = std::max(0.0, w0 - F_c / Izz * t[k]);
    INFO("t = " << t[k] << " s (stops at " << t_stop << " s): w = " << r.v(k, iw) << ", closed form " << expected);
    CHECK(r.v(k, iw) == Approx(expected).margin(2e-3));
  }
}

TEST_CASE("compliant inverse and forward dynamics agree with friction", "[compliant][friction][inverse]") {
  const CompliantModel cm = flexdyn_test::all_compliant(
      flexdyn_test::random_revolute_chain(4, 35),
      geared(FrictionLaw::coulomb_viscous(0.3, 0.02), FrictionLaw::stribeck(0.4, 0.7, 0.2)));
  std::mt19937 rng(36);
  flexdyn_test::check_inverse_then_forward(cm, rng, 5);
}

TEST_CASE("linearize(CompliantModel) matches central differences in the tangent space", "[compliant][linearize]") {
  // a floating base (a free flyer of the rigid model) carrying two compliant joints with friction
  std::mt19937 rng0(37);
  Model rigid;
  int parent = rigid.add_joint(0, JointModelTpl<double>::make(JointType::FreeFlyer, Eigen::Vector3d::UnitZ()), SE3(),
                               "base");
  rigid.append_body(parent, flexdyn_test::random_inertia(rng0));
  for (int i = 2; i <= 3; ++i) {
    parent = rigid.add_joint(parent, JointModelTpl<double>::make(JointType::Revolute,
                                                                 flexdyn_test::random_vector(3, rng0).normalized()),
                             flexdyn_test::random_placement(rng0), "j" + std::to_string(i));
    rigid.append_body(parent, flexdyn_test::random_inertia(rng0));
  }
  const std::vector<bool> which{false, false, true, true};
  std::vector<CompliantJointParams> par(4, geared(FrictionLaw::coulomb_viscous(0.3, 0.02),
                                                  FrictionLaw::rubber(0.5, 0.3, 0.44, 1.25)));
  par[1] = CompliantJointParams();
  const CompliantModel cm(rigid, which, par);
  std::mt19937 rng(38);
  Eigen::VectorXd q, v;
  random_state(cm, rng, q, v);
  const Eigen::VectorXd u = flexdyn_test::random_vector(cm.nu(), rng);
  const LinearSystem s = linearize(cm, q, v, u);
  const int n = cm.nv();
  REQUIRE(s.A.rows() == 2 * n);
  REQUIRE(s.B.cols() == cm.nu());
  CompliantData cd(cm);
  {  // the test's difference inverts integrate
    const Eigen::VectorXd xi = 0.3 * flexdyn_test::random_vector(n, rng);
    REQUIRE((difference(cm.augmented, q, integrate(cm.augmented, q, xi)) - xi).cwiseAbs().maxCoeff() < 1e-10);
  }
  // f(xi, v, u) = (xi', a) with q = integrate(q0, xi); xi' = d/dt difference(q0, q(t)) by central differences
  auto f = [&](const Eigen::VectorXd& xi, const Eigen::VectorXd& vv, const Eigen::VectorXd& uu) {
    const Eigen::VectorXd qx = integrate(cm.augmented, q, xi);
    const double h = 1e-4;
    const Eigen::VectorXd xi_dot = (difference(cm.augmented, q, integrate(cm.augmented, qx, h * vv)) -
                                    difference(cm.augmented, q, integrate(cm.augmented, qx, -h * vv))) / (2 * h);
    Eigen::VectorXd out(2 * n);
    out << xi_dot, compliant_forward_dynamics(cm, cd, qx, vv, uu);
    return out;
  };
  const double e = 1e-4;
  Eigen::MatrixXd A(2 * n, 2 * n), B(2 * n, cm.nu());
  for (int c = 0; c < 2 * n + cm.nu(); ++c) {
    Eigen::VectorXd xp = Eigen::VectorXd::Zero(n), xm = xp, vp = v, vm = v, up = u, um = u;
    if (c < n) { xp[c] += e; xm[c] -= e; }
    else if (c < 2 * n) { vp[c - n] += e; vm[c - n] -= e; }
    else { up[c - 2 * n] += e; um[c - 2 * n] -= e; }
    const Eigen::VectorXd col = (f(xp, vp, up) - f(xm, vm, um)) / (2 * e);
    if (c < 2 * n) A.col(c) = col;
    else B.col(c - 2 * n) = col;
  }
  const double scale = 1 + A.cwiseAbs().maxCoeff();
  INFO("max |A - A_fd| = " << (s.A - A).cwiseAbs().maxCoeff() << " of " << scale << ", kinematic block "
                           << (s.A - A).topRows(n).cwiseAbs().maxCoeff());
  CHECK((s.A - A).topRows(n).cwiseAbs().maxCoeff() < 1e-5);
  CHECK((s.A - A).cwiseAbs().maxCoeff() < 1e-5 * scale);
  CHECK((s.B - B).cwiseAbs().maxCoeff() < 1e-5 * (1 + B.cwiseAbs().maxCoeff()));
  CHECK(s.A.topLeftCorner(n, n).cwiseAbs().maxCoeff() > 0.01);  // the free flyers' chart term is there
  CHECK_THROWS_WITH(linearize(cm, q.head(3), v, u), Catch::Contains("q"));
}

TEST_CASE("bad friction parameters raise named errors", "[compliant][friction][errors]") {
  const Model rigid = flexdyn_test::random_revolute_chain(2, 39);
  auto build = [&](const CompliantJointParams& p) {
    return CompliantModel(rigid, {false, true, true}, {CompliantJointParams(), p, geared({}, {})});
  };
  CompliantJointParams p = geared(FrictionLaw::coulomb_viscous(-1.0), {});
  CHECK_THROWS_WITH(build(p), Catch::Contains("rotor friction") && Catch::Contains("coulomb"));
  p = geared({}, FrictionLaw::lugre(0.3, 0.5, 0.1, 1e4, 10));
  CHECK_THROWS_WITH(build(p), Catch::Contains("joint friction") && Catch::Contains("LuGre"));
  p = geared(FrictionLaw::coulomb_viscous(0.1), {});
  p.friction_epsilon = 0;
  CHECK_THROWS_WITH(build(p), Catch::Contains("friction_epsilon"));
  p = geared(FrictionLaw::coulomb_viscous(0.1), {});
  p.drive = DriveType::Direct;
  p.K_r = 50 * Eigen::Matrix3d::Identity();
  CHECK_THROWS_WITH(build(p), Catch::Contains("rotor friction needs a geared drive"));
  // friction on a rigid joint is refused, not ignored
  std::vector<CompliantJointParams> par(3, geared({}, {}));
  par[1].joint_friction = FrictionLaw::coulomb_viscous(0.1);
  CHECK_THROWS_WITH(CompliantModel(rigid, {false, false, true}, par), Catch::Contains("is rigid"));
  // and in closed chains
  ClosedLinkModel chain;
  const int l1 = chain.add_link("l1", 1.0, Eigen::Vector3d::Zero(), 0.01 * Eigen::Matrix3d::Identity());
  CHECK_THROWS_WITH(chain.add_joint("j", 0, l1, SE3(), SE3(), geared(FrictionLaw::coulomb_viscous(0.1), {})),
                    Catch::Contains("closed chains"));
}

TEST_CASE("friction is read from the URDF extension, and bad friction elements name file, line and joint",
          "[compliant][friction][urdf]") {
  auto robot = [](const std::string& friction) {
    return "<robot name=\"r\">\n<link name=\"base\"/>\n<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/>"
           "<child link=\"l1\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n"
           "<flexdyn:compliance>\n<translational stiffness=\"1e5\"/><rotational stiffness=\"100\"/>"
           "<actuator rotor_inertia=\"0.01\" gear_ratio=\"10\"/>\n" + friction +
           "\n</flexdyn:compliance></joint>\n<link name=\"l1\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" "
           "ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>\n</robot>";
  };
  const CompliantModel cm = load_compliant_urdf_string(
      robot("<friction on=\"rotor\" law=\"coulomb\" F=\"0.02\" c=\"1e-4\"/>\n"
            "<friction on=\"joint\" law=\"stribeck\" F=\"1.5\" Fs=\"2\" ws=\"0.05\" delta=\"1.5\" epsilon=\"2e-3\"/>"),
      false, "f.urdf");
  const CompliantJointParams& p = cm.params[1];
  CHECK(p.rotor_friction.kind == FrictionKind::Coulomb);
  CHECK(p.rotor_friction.coulomb == 0.02);
  CHECK(p.rotor_friction.viscous == 1e-4);
  CHECK(p.joint_friction.kind == FrictionKind::Stribeck);
  CHECK(p.joint_friction.breakaway() == Approx(2.0));
  CHECK(p.joint_friction.stribeck_exponent == 1.5);
  CHECK(p.friction_epsilon == 2e-3);
  const CompliantModel rubber =
      load_compliant_urdf_string(robot("<friction on=\"joint\" law=\"rubber\" F=\"2\" a1=\"0.3\" a2=\"0.44\" lambda=\"1.25\"/>"));
  CHECK(rubber.params[1].joint_friction.kind == FrictionKind::Rubber);
  CHECK(load_compliant_urdf_string(robot("<friction on=\"rotor\" c=\"0.01\"/>")).params[1].rotor_friction.viscous == 0.01);
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<friction law=\"coulomb\" F=\"1\"/>"), false, "f.urdf"),
                    Catch::Contains("f.urdf:6: joint 'j1'") && Catch::Contains("on=\"rotor\" or on=\"joint\""));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<friction on=\"rotor\" law=\"sticky\" F=\"1\"/>"), false, "f.urdf"),
                    Catch::Contains("f.urdf:6") && Catch::Contains("unknown friction law 'sticky'"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<friction on=\"rotor\" law=\"stribeck\" F=\"1\"/>"), false, "f.urdf"),
                    Catch::Contains("f.urdf:6") && Catch::Contains("needs Fs="));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<friction on=\"joint\" F=\"1\"/>"), false, "f.urdf"),
                    Catch::Contains("key 'F' needs a friction law"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<friction on=\"joint\" law=\"coulomb\" F=\"-1\"/>"), false, "f.urdf"),
                    Catch::Contains("f.urdf:") && Catch::Contains("joint 'j1'") && Catch::Contains("joint friction"));
  CHECK_THROWS_WITH(load_compliant_urdf_string(robot("<friction on=\"joint\" law=\"lugre\" F=\"1\" Fs=\"2\" ws=\"0.1\" "
                                                     "sigma0=\"1e4\"/>"), false, "f.urdf"),
                    Catch::Contains("LuGre"));
}
