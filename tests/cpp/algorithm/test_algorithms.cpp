// Rigid-body algorithms: closed forms, internal consistency, conservation laws.
#include <catch2/catch.hpp>

#include <Eigen/Cholesky>

#include "test_models.hpp"

using namespace flexdyn;
using flexdyn_test::random_tree;
using flexdyn_test::random_vector;

namespace {
double max_abs(const Eigen::MatrixXd& x) { return x.cwiseAbs().maxCoeff(); }

/// log of a rotation matrix as a rotation vector
Eigen::Vector3d log3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// world-frame spatial momentum of all bodies
Vector6<double> total_momentum(const Model& model, Data& data, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& v) {
  forward_kinematics(model, data, q, v);
  Vector6<double> h = Vector6<double>::Zero();
  for (int i = 1; i < model.njoints; ++i) h += data.oMi[i].act_force(model.inertias[i] * data.v[i]);
  return h;
}

/// kinetic + gravitational potential energy
double total_energy(const Model& model, Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const Eigen::MatrixXd M = crba(model, data, q);
  forward_kinematics(model, data, q);
  double V = 0;
  for (int i = 1; i < model.njoints; ++i) {
    const Eigen::Vector3d c = data.oMi[i].R * model.inertias[i].com + data.oMi[i].p;
    V -= model.inertias[i].mass * model.gravity.head<3>().dot(c);
  }
  return 0.5 * v.dot(M * v) + V;
}

/// one RK4 step of qdd = aba(q, v, tau) on the configuration manifold
void rk4_step(const Model& model, Data& data, Eigen::VectorXd& q, Eigen::VectorXd& v,
              const Eigen::VectorXd& tau, double h) {
  auto acc = [&](const Eigen::VectorXd& qq, const Eigen::VectorXd& vv) -> Eigen::VectorXd {
    return aba(model, data, qq, vv, tau);
  };
  const Eigen::VectorXd k1v = acc(q, v), k1q = v;
  const Eigen::VectorXd q2 = integrate(model, q, 0.5 * h * k1q), v2 = v + 0.5 * h * k1v;
  const Eigen::VectorXd k2v = acc(q2, v2), k2q = v2;
  const Eigen::VectorXd q3 = integrate(model, q, 0.5 * h * k2q), v3 = v + 0.5 * h * k2v;
  const Eigen::VectorXd k3v = acc(q3, v3), k3q = v3;
  const Eigen::VectorXd q4 = integrate(model, q, h * k3q), v4 = v + h * k3v;
  const Eigen::VectorXd k4v = acc(q4, v4), k4q = v4;
  q = integrate(model, q, h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q));
  v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
}
}  // namespace

TEST_CASE("planar 2R arm matches its closed-form dynamics", "[rnea][crba][closed-form]") {
  const Model model = load_urdf(FLEXDYN_MODELS_DIR "/planar_2r.urdf");
  Data data(model);
  const double m1 = 2.0, m2 = 1.0, l1 = 1.0, l2 = 0.5, Ic = 0.001, g = 9.81;
  std::mt19937 rng(11);
  for (int k = 0; k < 25; ++k) {
    const Eigen::Vector2d q = random_vector(2, rng, 3.0), v = random_vector(2, rng, 2.0),
                          a = random_vector(2, rng, 2.0);
    const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
    Eigen::Matrix2d M;
    M(0, 0) = m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2 * l1 * l2 * c2) + 2 * Ic;
    M(0, 1) = M(1, 0) = m2 * (l2 * l2 + l1 * l2 * c2) + Ic;
    M(1, 1) = m2 * l2 * l2 + Ic;
    const double h = m2 * l1 * l2 * s2;
    const Eigen::Vector2d C(-h * (2 * v[0] * v[1] + v[1] * v[1]), h * v[0] * v[0]);
    // rotation about +y turns +x towards -z: heights -l sin(angle)
    const Eigen::Vector2d G(-g * ((m1 + m2) * l1 * std::cos(q[0]) + m2 * l2 * std::cos(q[0] + q[1])),
                            -g * m2 * l2 * std::cos(q[0] + q[1]));
    CHECK(max_abs(crba(model, data, q) - M) < 1e-12);
    CHECK(max_abs(generalized_gravity(model, data, q) - G) < 1e-12);
    CHECK(max_abs(rnea(model, data, q, v, a) - (M * a + C + G)) < 1e-11);
    CHECK(max_abs(aba(model, data, q, v, M * a + C + G) - a) < 1e-10);
  }
}

TEST_CASE("RNEA, ABA and CRBA are mutually consistent on random trees", "[rnea][aba][crba]") {
  for (bool floating : {false, true}) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
      const Model model = random_tree(14, seed, floating);
      Data data(model);
      std::mt19937 rng(seed);
      for (int k = 0; k < 10; ++k) {
        const Eigen::VectorXd q = random_configuration(model, rng);
        const Eigen::VectorXd v = random_vector(model.nv, rng), a = random_vector(model.nv, rng);
        const Eigen::VectorXd tau = rnea(model, data, q, v, a);
        CHECK(max_abs(aba(model, data, q, v, tau) - a) < 1e-9);
        const Eigen::MatrixXd M = crba(model, data, q);
        CHECK(max_abs(M - M.transpose()) == 0.0);
        CHECK(Eigen::LLT<Eigen::MatrixXd>(M).info() == Eigen::Success);
        const Eigen::VectorXd nle = nonlinear_effects(model, data, q, v);
        CHECK(max_abs(M * a + nle - tau) < 1e-9);
        const Eigen::VectorXd gq = generalized_gravity(model, data, q);
        for (int c = 0; c < model.nv; ++c) {
          const Eigen::VectorXd col = rnea(model, data, q, Eigen::VectorXd::Zero(model.nv),
                                           Eigen::VectorXd::Unit(model.nv, c)) - gq;
          CHECK(max_abs(col - M.col(c)) < 1e-10);
        }
      }
    }
  }
}

TEST_CASE("external forces enter as -J^T f", "[rnea][aba]") {
  const Model model = random_tree(9, 21, true);
  Data data(model);
  std::mt19937 rng(5);
  const Eigen::VectorXd q = random_configuration(model, rng);
  const Eigen::VectorXd v = random_vector(model.nv, rng), a = random_vector(model.nv, rng);
  AlignedVector<Vector6<double>> fext(model.njoints, Vector6<double>::Zero());
  for (int i = 1; i < model.njoints; ++i) fext[i] = Vector6<double>::Random();
  Eigen::VectorXd expected = rnea(model, data, q, v, a);
  compute_joint_jacobians(model, data, q);
  Eigen::MatrixXd J(6, model.nv);
  for (int i = 1; i < model.njoints; ++i) {
    frame_jacobian(model, data, model.frame_id(model.names[i], FrameType::Joint), ReferenceFrame::Local, J);
    expected -= J.transpose() * fext[i];
  }
  CHECK(max_abs(rnea(model, data, q, v, a, fext) - expected) < 1e-10);
  CHECK(max_abs(aba(model, data, q, v, expected, fext) - a) < 1e-9);
}

TEST_CASE("frame Jacobians equal finite differences of forward kinematics", "[jacobian][fk]") {
  for (bool floating : {false, true}) {
    const Model model = random_tree(10, 31, floating);
    Data data(model);
    std::mt19937 rng(6);
    const double eps = 1e-6;
    for (int k = 0; k < 5; ++k) {
      const Eigen::VectorXd q = random_configuration(model, rng);
      const Eigen::VectorXd dq = random_vector(model.nv, rng);
      compute_joint_jacobians(model, data, q);
      for (int f = 0; f < model.nframes(); ++f) {
        Eigen::MatrixXd Jl(6, model.nv), Jw(6, model.nv), Jlwa(6, model.nv);
        frame_jacobian(model, data, f, ReferenceFrame::Local, Jl);
        frame_jacobian(model, data, f, ReferenceFrame::World, Jw);
        frame_jacobian(model, data, f, ReferenceFrame::LocalWorldAligned, Jlwa);
        const SE3 X = data.oMf[f];
        Data dp(model), dm(model);
        forward_kinematics(model, dp, integrate(model, q, eps * dq));
        forward_kinematics(model, dm, integrate(model, q, -eps * dq));
        const SE3 Xp = update_frame_placement(model, dp, f), Xm = update_frame_placement(model, dm, f);
        const Eigen::Vector3d v_fd = (Xp.p - Xm.p) / (2 * eps);
        const Eigen::Vector3d w_fd = log3(Xp.R * Xm.R.transpose()) / (2 * eps);
        const Vector6<double> lwa = Jlwa * dq;
        CHECK((lwa.head<3>() - v_fd).norm() < 1e-6);
        CHECK((lwa.tail<3>() - w_fd).norm() < 1e-6);
        const Vector6<double> loc = Jl * dq;
        CHECK((loc.head<3>() - X.R.transpose() * v_fd).norm() < 1e-6);
        CHECK((loc.tail<3>() - X.R.transpose() * w_fd).norm() < 1e-6);
        const Vector6<double> wor = Jw * dq;  // velocity of the body point at the world origin
        CHECK((wor.head<3>() - (v_fd - w_fd.cross(X.p))).norm() < 1e-6);
      }
      // forward_kinematics velocities equal the local joint Jacobians
      forward_kinematics(model, data, q, dq);
      for (int i = 1; i < model.njoints; ++i) {
        Eigen::MatrixXd Jl(6, model.nv);
        compute_joint_jacobians(model, data, q);
        frame_jacobian(model, data, model.frame_id(model.names[i], FrameType::Joint), ReferenceFrame::Local, Jl);
        Data d2(model);
        forward_kinematics(model, d2, q, dq);
        CHECK((d2.v[i] - Jl * dq).norm() < 1e-12);
      }
    }
  }
}

TEST_CASE("a free-floating system conserves momentum, a conservative one energy", "[aba][conservation]") {
  SECTION("momentum of a free-floating tree without gravity") {
    Model model = random_tree(7, 41, true);
    model.gravity.setZero();
    Data data(model);
    std::mt19937 rng(8);
    Eigen::VectorXd q = random_configuration(model, rng), v = random_vector(model.nv, rng);
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv);
    const Vector6<double> h0 = total_momentum(model, data, q, v);
    for (int s = 0; s < 800; ++s) rk4_step(model, data, q, v, tau, 2.5e-4);
    const Vector6<double> h1 = total_momentum(model, data, q, v);
    CHECK((h1 - h0).norm() < 1e-8 * (1 + h0.norm()));
  }
  SECTION("energy of a fixed-base tree under gravity") {
    const Model model = random_tree(6, 43, false);
    Data data(model);
    std::mt19937 rng(9);
    Eigen::VectorXd q = random_configuration(model, rng), v = random_vector(model.nv, rng);
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv);
    const double E0 = total_energy(model, data, q, v);
    double drift = 0;
    for (int s = 0; s < 200; ++s) {
      rk4_step(model, data, q, v, tau, 5e-4);
      drift = std::max(drift, std::abs(total_energy(model, data, q, v) - E0));
    }
    CHECK(drift < 1e-7 * (1 + std::abs(E0)));
  }
}

TEST_CASE("bad arguments raise ArgumentError naming the argument", "[errors]") {
  const Model model = random_tree(5, 51, true);
  Data data(model);
  const Eigen::VectorXd q = neutral(model), v = Eigen::VectorXd::Zero(model.nv);
  CHECK_THROWS_WITH(rnea(model, data, Eigen::VectorXd::Zero(3), v, v),
                    Catch::Contains("rnea: q has size 3, expected " + std::to_string(model.nq)));
  CHECK_THROWS_WITH(aba(model, data, q, Eigen::VectorXd::Zero(2), v), Catch::Contains("aba: v has size 2"));
  CHECK_THROWS_WITH(crba(model, data, Eigen::VectorXd::Zero(1)), Catch::Contains("crba: q has size 1"));
  Eigen::VectorXd bad = v;
  bad[1] = std::nan("");
  CHECK_THROWS_WITH(rnea(model, data, q, bad, v), Catch::Contains("v[1]") && Catch::Contains("not finite"));
  const Model other = random_tree(3, 52, false);
  Data other_data(other);
  CHECK_THROWS_AS(rnea(model, other_data, q, v, v), ArgumentError);
  Eigen::VectorXd q_bad_quat = q;
  q_bad_quat.segment<4>(3) << 1, 1, 0, 0;
  CHECK_THROWS_WITH(check_configuration(model, q_bad_quat, "test"), Catch::Contains("quaternion"));
  CHECK_THROWS_AS(model.frame_id("no_such_frame"), ArgumentError);
  // a massless leaf makes the articulated inertia singular: a named error, not a NaN
  Model massless;
  massless.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()), SE3(), "j");
  Data md(massless);
  CHECK_THROWS_WITH(aba(massless, md, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)),
                    Catch::Contains("joint 'j'"));
  Model dfs;
  const auto rz = JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ());
  dfs.add_joint(dfs.add_joint(0, rz, SE3(), "a"), rz, SE3(), "b");
  dfs.add_joint(0, rz, SE3(), "c");  // back to the root: fine
  CHECK_THROWS_WITH(dfs.add_joint(1, rz, SE3(), "d"), Catch::Contains("depth-first"));
  Model m2;
  CHECK_THROWS_AS(m2.add_joint(3, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()), SE3(), "x"),
                  ModelError);
  CHECK_THROWS_AS(m2.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::Zero()), SE3(), "x"),
                  ModelError);
}

TEST_CASE("aba names the joint where the mass matrix is singular, never a NaN", "[aba][errors]") {
  const auto rz = JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ());
  const auto rx = JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitX());
  const Inertia arm(2.0, Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(0.01, 0.02, 0.02).asDiagonal());
  auto aba_at = [](const Model& m, double angle) {
    Data d(m);
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(m.nv, angle), v = Eigen::VectorXd::Constant(m.nv, 0.5);
    return Eigen::VectorXd(aba(m, d, q, v, Eigen::VectorXd::Ones(m.nv)));
  };
  SECTION("a massless link under a revolute joint (Romeo's fingers): D = S^T I^A S = 0") {
    Model m;
    const int shoulder = m.add_joint(0, rz, SE3(), "shoulder");
    m.append_body(shoulder, arm);
    m.add_joint(shoulder, rx, SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.6, 0, 0)), "finger");
    for (double angle : {0.0, 0.7})
      CHECK_THROWS_WITH(aba_at(m, angle),
                        Catch::Contains("aba: the mass matrix is singular about joint 'finger'") &&
                            Catch::Contains("forward dynamics is undefined there") &&
                            Catch::Contains("no mass or inertia"));
    CHECK_THROWS_AS(aba_at(m, 0.3), ModelError);
    // the same on the other scalars (the check compares value_of(D), no operation of the scalar)
    const ModelTpl<Counted> mc = m.cast<Counted>();
    DataTpl<Counted> dc(mc);
    const VectorX<Counted> xc = VectorX<Counted>::Constant(2, Counted(0.2));
    CHECK_THROWS_WITH(aba(mc, dc, xc, xc, xc), Catch::Contains("joint 'finger'"));
    const ModelTpl<Dual> md = m.cast<Dual>();
    DataTpl<Dual> dd(md);
    const VectorX<Dual> xd = VectorX<Dual>::Constant(2, Dual(0.2));
    CHECK_THROWS_WITH(aba(md, dd, xd, xd, xd), Catch::Contains("joint 'finger'"));
    // a tiny inertia on the finger (what InertiaRepair::Clamp adds) makes it regular: finite, consistent
    m.append_body(2, Inertia(1e-3, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 4e-8));
    Data d(m);
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.7), v = Eigen::VectorXd::Constant(2, 0.5);
    const Eigen::VectorXd tau = Eigen::VectorXd::Ones(2);
    const Eigen::VectorXd ddq = aba(m, d, q, v, tau);
    REQUIRE(ddq.allFinite());
    CHECK((rnea(m, d, q, v, ddq) - tau).norm() < 1e-9 * ddq.norm());
  }
  SECTION("a massless link between two coaxial joints: D is round-off, not an exact zero") {
    Model m;
    const int a = m.add_joint(0, rz, SE3(), "a");
    m.add_joint(a, rz, SE3(), "b");
    m.append_body(2, arm);
    for (double angle : {0.0, 0.3, 1.1, -2.0})
      CHECK_THROWS_WITH(aba_at(m, angle), Catch::Contains("singular about joint 'a'"));
  }
  SECTION("a nearly massless link (1e-12 kg m^2, the six-joint model of a compliant joint) between coaxial joints") {
    Model m;
    const int a = m.add_joint(0, rz, SE3(), "a");
    m.append_body(a, Inertia(1e-9, Eigen::Vector3d::Zero(), 1e-12 * Eigen::Matrix3d::Identity()));
    m.add_joint(a, rz, SE3(), "b");
    m.append_body(2, arm);
    Data d(m);
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.3), v = Eigen::VectorXd::Constant(2, 0.5);
    const Eigen::VectorXd tau(Eigen::Vector2d(0.0, 1.0));
    // ill-conditioned (D ~ 1e-12 of I^A about 'a': the light link spins up ~1e12 rad/s^2) but
    // defined: a finite answer that rnea reproduces
    const Eigen::VectorXd ddq = aba(m, d, q, v, tau);
    REQUIRE(ddq.allFinite());
    CHECK(std::abs(ddq[0]) > 1e9);
    CHECK((rnea(m, d, q, v, ddq) - tau).norm() < 1e-3);
  }
  SECTION("an indefinite body about its own axis: D < 0") {
    Model m;
    const int j = m.add_joint(0, rz, SE3(), "j");
    m.append_body(j, Inertia(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.1, -0.05).asDiagonal()));
    CHECK_THROWS_WITH(aba_at(m, 0.2), Catch::Contains("not positive definite about joint 'j'") &&
                                          Catch::Contains("negative"));
  }
  SECTION("a free flyer over a massless base") {
    Model m;
    const int root = m.add_joint(0, JointModelTpl<double>::make(JointType::FreeFlyer, Eigen::Vector3d::UnitZ()),
                                 SE3(), "root_joint");
    m.append_body(m.add_joint(root, rz, SE3(), "j"), arm);
    Data d(m);
    const Eigen::VectorXd q = neutral(m), v = Eigen::VectorXd::Zero(m.nv);
    CHECK_THROWS_WITH(aba(m, d, q, v, v), Catch::Contains("about joint 'root_joint'") && Catch::Contains("free flyer"));
  }
  SECTION("physical bodies stay far from the threshold: a thin rod about its own axis") {
    Model m;
    const int j = m.add_joint(0, rz, SE3(), "j");  // rod along z, 1 m long, 1 mm radius, centre 0.5 m up
    const double mass = 1, r = 1e-3, L = 1;
    m.append_body(j, Inertia(mass, Eigen::Vector3d(0, 0, 0.5),
                             Eigen::Vector3d(mass * L * L / 12, mass * L * L / 12, mass * r * r / 2).asDiagonal()));
    const Eigen::VectorXd ddq = aba_at(m, 0.4);
    CHECK(ddq[0] == Approx(1 / (mass * r * r / 2)));  // tau = 1, no velocity-product torque about the axis
  }
}

TEST_CASE("armature: a geared pendulum matches its closed form in crba, rnea and aba", "[armature][closed-form]") {
  // a point-like link of mass m at distance l on a revolute joint about y, driven through a gear of
  // ratio N by a rotor of inertia I_a: M = m l^2 + I_c + N^2 I_a, tau = M a - m g l cos q
  const double m = 1.5, l = 0.4, Ic = 0.002, N = 30, Ia = 2e-5, g = 9.81;
  Model model;
  const int j = model.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitY()), SE3(),
                                "pendulum");
  model.append_body(j, Inertia(m, Eigen::Vector3d(l, 0, 0), Ic * Eigen::Matrix3d::Identity()));
  REQUIRE(model.armature.size() == 1);
  CHECK(model.armature[0] == 0.0);
  model.armature[0] = N * N * Ia;
  Data data(model);
  std::mt19937 rng(4);
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd q = random_vector(1, rng, 3.0), v = random_vector(1, rng, 2.0), a = random_vector(1, rng, 2.0);
    const double M = m * l * l + Ic + N * N * Ia;
    const double G = -g * m * l * std::cos(q[0]);  // rotation about +y turns +x towards -z
    CHECK(crba(model, data, q)(0, 0) == Approx(M).epsilon(1e-13));
    CHECK(rnea(model, data, q, v, a)[0] == Approx(M * a[0] + G).epsilon(1e-12));
    CHECK(aba(model, data, q, v, Eigen::VectorXd::Constant(1, 0.7))[0] == Approx((0.7 - G) / M).epsilon(1e-12));
    CHECK(nonlinear_effects(model, data, q, v)[0] == Approx(G).epsilon(1e-12));  // no armature term without a
  }
  // a rotor alone (a massless link) makes the joint regular for aba
  Model rotor_only;
  rotor_only.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()), SE3(), "r");
  rotor_only.armature[0] = 0.5;
  Data dr(rotor_only);
  CHECK(aba(rotor_only, dr, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1))[0] ==
        Approx(2.0));
  // a negative, non-finite or wrongly sized armature is refused by every algorithm
  Model bad = model;
  bad.armature[0] = -1;
  Data db(bad);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(1);
  CHECK_THROWS_WITH(rnea(bad, db, z, z, z), Catch::Contains("rnea: model.armature[0]") && Catch::Contains(">= 0"));
  bad.armature[0] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(crba(bad, db, z), ArgumentError);
  bad.armature.resize(2);
  bad.armature.setZero();
  CHECK_THROWS_WITH(aba(bad, db, z, z, z), Catch::Contains("model.armature has size 2, expected nv = 1"));
}

TEST_CASE("armature: RNEA, ABA, CRBA and hybrid dynamics stay consistent, free flyers included", "[armature][rnea][aba][crba]") {
  // random trees (fixed and floating) and a free flyer in the middle of a chain, all dofs with armature
  std::vector<Model> models;
  for (bool floating : {false, true})
    for (unsigned seed = 1; seed <= 3; ++seed) models.push_back(random_tree(10, seed, floating));
  {
    Model m;
    const Inertia body(1.2, Eigen::Vector3d(0.1, 0.05, -0.02), Eigen::Vector3d(0.02, 0.03, 0.04).asDiagonal());
    const int a = m.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitZ()), SE3(), "a");
    m.append_body(a, body);
    const SE3 off(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0, 0));
    const int f = m.add_joint(a, JointModelTpl<double>::make(JointType::FreeFlyer, Eigen::Vector3d::UnitZ()), off, "f");
    m.append_body(f, body);
    const int b = m.add_joint(f, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitX()), off, "b");
    m.append_body(b, body);
    models.push_back(m);
  }
  for (Model& model : models) {
    std::mt19937 rng(17);
    Data plain(model);
    for (int k = 0; k < model.nv; ++k) model.armature[k] = std::uniform_real_distribution<double>(0.01, 2.0)(rng);
    Data data(model);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = random_configuration(model, rng);
      const Eigen::VectorXd v = random_vector(model.nv, rng), a = random_vector(model.nv, rng);
      const Eigen::VectorXd tau = rnea(model, data, q, v, a);
      const Eigen::MatrixXd M = crba(model, data, q);
      CHECK(max_abs(M - M.transpose()) == 0.0);
      CHECK(max_abs(tau - (M * a + nonlinear_effects(model, data, q, v))) < 1e-9);
      CHECK(max_abs(aba(model, data, q, v, tau) - a) < 1e-9);
      // the armature is the whole difference from the same tree without it
      Model without = model;
      without.armature.setZero();
      CHECK(max_abs(M - crba(without, plain, q) - Eigen::MatrixXd(model.armature.asDiagonal())) < 1e-12);
      CHECK(max_abs(tau - rnea(without, plain, q, v, a) - model.armature.cwiseProduct(a)) < 1e-10);
      // hybrid dynamics: every other joint prescribed
      std::vector<bool> prescribed(static_cast<std::size_t>(model.njoints), false);
      for (int i = 1; i < model.njoints; i += 2) prescribed[static_cast<std::size_t>(i)] = true;
      Eigen::VectorXd tau_free = tau;
      for (int i = 1; i < model.njoints; i += 2)
        tau_free.segment(model.joints[i].idx_v, model.joints[i].nv()).setConstant(1e3);  // ignored
      const Eigen::VectorXd ddq = hybrid_dynamics(model, data, q, v, tau_free, a, prescribed);
      CHECK(max_abs(ddq - a) < 1e-9);
      for (int i = 1; i < model.njoints; i += 2)
        for (int c = model.joints[i].idx_v; c < model.joints[i].idx_v + model.joints[i].nv(); ++c)
          CHECK(data.tau[c] == Approx(tau[c]).margin(1e-9));
    }
  }
}

TEST_CASE("planar joints: RNEA, ABA and CRBA agree and an unforced planar tree keeps its energy",
          "[rnea][aba][crba][planar]") {
  for (unsigned seed : {3u, 4u, 5u}) {
    std::mt19937 rng(seed);
    Model model;
    const Eigen::Vector3d normal = Eigen::Vector3d::Random().normalized();
    int last = model.add_joint(0, JointModelTpl<double>::make(JointType::Planar, normal),
                               flexdyn_test::random_placement(rng), "base");
    model.append_body(last, flexdyn_test::random_inertia(rng));
    for (int i = 1; i <= 5; ++i) {
      const JointType t = i % 3 == 0 ? JointType::Prismatic : JointType::Revolute;
      last = model.add_joint(i == 4 ? 1 : last, JointModelTpl<double>::make(t, Eigen::Vector3d::Random().normalized()),
                             flexdyn_test::random_placement(rng), "j" + std::to_string(i));
      model.append_body(last, flexdyn_test::random_inertia(rng));
    }
    REQUIRE(model.nq == 4 + 5);
    REQUIRE(model.nv == 3 + 5);
    Data data(model);
    for (int k = 0; k < 10; ++k) {
      const Eigen::VectorXd q = random_configuration(model, rng);
      const Eigen::VectorXd v = random_vector(model.nv, rng), a = random_vector(model.nv, rng);
      const Eigen::VectorXd tau = rnea(model, data, q, v, a);
      CHECK(max_abs(aba(model, data, q, v, tau) - a) < 1e-9);
      const Eigen::MatrixXd M = crba(model, data, q);
      CHECK(max_abs(M * a + nonlinear_effects(model, data, q, v) - tau) < 1e-9);
      const Eigen::VectorXd gq = generalized_gravity(model, data, q);
      for (int c = 0; c < model.nv; ++c)
        CHECK(max_abs(rnea(model, data, q, Eigen::VectorXd::Zero(model.nv), Eigen::VectorXd::Unit(model.nv, c)) - gq -
                      M.col(c)) < 1e-10);
    }
    Eigen::VectorXd q = random_configuration(model, rng), v = random_vector(model.nv, rng);
    const double E0 = total_energy(model, data, q, v);
    double drift = 0;
    for (int s = 0; s < 200; ++s) {
      rk4_step(model, data, q, v, Eigen::VectorXd::Zero(model.nv), 5e-4);
      drift = std::max(drift, std::abs(total_energy(model, data, q, v) - E0));
    }
    CHECK(drift < 1e-7 * (1 + std::abs(E0)));
  }
  // a planar joint that moves no mass is named
  Model massless;
  massless.add_joint(0, JointModelTpl<double>::make(JointType::Planar, Eigen::Vector3d::UnitZ()), SE3(), "slider");
  Data md(massless);
  CHECK_THROWS_WITH(aba(massless, md, neutral(massless), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)),
                    Catch::Contains("joint 'slider'") && Catch::Contains("planar joint") &&
                        !Catch::Contains("free flyer"));
}
