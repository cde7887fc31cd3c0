// Measures of parallel-driven arms: the task Jacobian in motor coordinates against the
// closed form of absolute-angle drives, the dynamic ellipsoid against the constrained
// forward dynamics, and the redundant 3-DOF arm's optimum along its self-motion.
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>

#include <cmath>
#include <random>

using namespace flexdyn;

namespace {

const std::string kModels = FLEXDYN_MODELS_DIR;
const double L1 = 0.5, L2 = 0.4, L3 = 0.25;  // models/parallel_3dof.urdf

Eigen::Vector2d u(double a) { return {std::cos(a), std::sin(a)}; }
Eigen::Vector2d du(double a) { return {-std::sin(a), std::cos(a)}; }

/// Absolute link directions of the 3-DOF arm from its motor angles: upper = m1, forearm = m2 + pi
/// (its rear arm parallels crank 2), hand = m3.
Eigen::Vector3d directions(const Eigen::Vector3d& m) { return {m[0], m[1] + M_PI, m[2]}; }

Eigen::MatrixXd closed_form_jacobian(const Eigen::Vector3d& motors) {
  const Eigen::Vector3d p = directions(motors);
  Eigen::MatrixXd J(2, 3);
  J.col(0) = L1 * du(p[0]);
  J.col(1) = L2 * du(p[1]);
  J.col(2) = L3 * du(p[2]);
  return J;
}

/// The end-effector frame of a parallel arm, and its planar (x, z) position task.
int end_effector(const RigidLoopModel& rm) {
  return rm.frame[static_cast<std::size_t>(rm.graph.frame_index("end_effector"))];
}
Task xz_plane() {
  Task t;
  t.rows = {0, 2};
  return t;
}

/// Assembled configuration of a parallel arm for motor angles (a guess on the parallelogram branch).
Eigen::VectorXd assemble_arm(const RigidLoopModel& rm, RigidLoopData& d, const Eigen::VectorXd& motors) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(rm.nv());
  const ClosedLinkModel& g = rm.graph;
  auto set = [&](const char* joint, double value) {
    const int j = g.joint_index(joint);
    if (j >= 0 && rm.dof(j) >= 0) q[rm.dof(j)] = value;
  };
  // parallelogram branch: each rod parallels the link it drives
  set("motor1", motors[0]);
  set("motor2", motors[1]);
  set("crank2_rod2", motors[0] - motors[1]);
  set("elbow", motors[1] + M_PI - motors[0]);
  if (motors.size() == 3) {
    set("motor3", motors[2]);
    set("crank3_rod3", motors[0] - motors[2]);
    set("bell_pivot", motors[2] - motors[0]);
    set("bell_rod4", motors[1] + M_PI - motors[2]);
    set("wrist", motors[2] - motors[1] - M_PI);
  }
  return assemble(rm, d, q).q;
}

}  // namespace

TEST_CASE("parallel-driven 3-DOF arm: motor-space task Jacobian equals the absolute-angle closed form",
          "[parallel][manipulability]") {
  const RigidLoopModel rm(load_closed_link_urdf(kModels + "/parallel_3dof.urdf"));
  REQUIRE(rm.actuated.size() == 3);
  REQUIRE(rm.loops.size() == 3);
  RigidLoopData d(rm);
  const int ee = end_effector(rm);
  const Task plane = xz_plane();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::Vector3d motors(0.6 + 0.5 * U(rng), 2.2 + 0.5 * U(rng), 0.3 + 0.8 * U(rng));
    const Eigen::VectorXd q = assemble_arm(rm, d, motors);
    const Eigen::MatrixXd Ja = task_jacobian(rm, d, q, ee, plane);
    CHECK((Ja - closed_form_jacobian(motors)).cwiseAbs().maxCoeff() < 1e-9);
    // Cauchy-Binet: w^2 = sum_{i<j} (L_i L_j sin(phi_i - phi_j))^2
    const Eigen::Vector3d p = directions(motors);
    const double w2 = std::pow(L1 * L2 * std::sin(p[0] - p[1]), 2) + std::pow(L1 * L3 * std::sin(p[0] - p[2]), 2) +
                      std::pow(L2 * L3 * std::sin(p[1] - p[2]), 2);
    CHECK(manipulability(Ja) == Approx(std::sqrt(w2)).epsilon(1e-9));
  }
}

TEST_CASE("parallel dynamic manipulability: x_dd = J_a M_a^-1 u + b matches the constrained dynamics",
          "[parallel][dynamic]") {
  for (const char* file : {"/parallel_2dof.urdf", "/parallel_3dof.urdf"}) {
    const RigidLoopModel rm(load_closed_link_urdf(kModels + file));
    RigidLoopData d(rm);
    const int ee = end_effector(rm);
    const Task plane = xz_plane();
    const auto na = static_cast<Eigen::Index>(rm.actuated.size());
    const Eigen::VectorXd motors = Eigen::Vector3d(0.7, 2.4, 0.2).head(na);
    const Eigen::VectorXd q = assemble_arm(rm, d, motors);
    const Eigen::VectorXd v = assemble_velocity(rm, d, q, Eigen::VectorXd::LinSpaced(na, 0.8, -0.5));
    const DynamicManipulability dm = dynamic_manipulability(rm, d, q, v, ee, plane);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int trial = 0; trial < 4; ++trial) {
      Eigen::VectorXd uvec(na), tau = Eigen::VectorXd::Zero(rm.nv());
      for (Eigen::Index k = 0; k < na; ++k) tau[rm.actuated[k]] = uvec[k] = 5 * U(rng);
      const Eigen::VectorXd a = constrained_forward_dynamics(rm, d, q, v, tau);
      Matrix6X<double> a6(6, 1);
      a6.col(0) = frame_classical_acceleration(rm.tree, d.tree, q, v, a, ee);
      const Eigen::VectorXd xdd = task_rows(a6, plane).col(0);
      INFO(file);
      CHECK((xdd - (dm.JMinv * uvec + dm.ellipsoid.center)).cwiseAbs().maxCoeff() < 1e-8 * (1 + xdd.norm()));
    }
  }
}

TEST_CASE("redundant parallel-driven 3-DOF arm: the optimum along the self-motion", "[parallel][optimum]") {
  const RigidLoopModel rm(load_closed_link_urdf(kModels + "/parallel_3dof.urdf"));
  RigidLoopData d(rm);
  const int ee = end_effector(rm);
  const Task plane = xz_plane();
  const Eigen::Vector3d m0(1.0, 2.9, 0.9);
  const Eigen::VectorXd q0 = assemble_arm(rm, d, m0);
  forward_kinematics(rm.tree, d.tree, q0);
  const Eigen::Vector3d p0 = update_frame_placement(rm.tree, d.tree, ee).p;
  const RedundancyOptimum opt = optimize_redundant_configuration(rm, d, q0, ee, plane);
  CHECK(opt.measure > opt.initial_measure);
  CHECK(opt.projected_gradient < 1e-6);
  forward_kinematics(rm.tree, d.tree, opt.q);
  const Eigen::Vector3d p1 = update_frame_placement(rm.tree, d.tree, ee).p;
  CHECK(std::abs(p1.x() - p0.x()) < 1e-9);
  CHECK(std::abs(p1.z() - p0.z()) < 1e-9);
  // a local maximum of the closed-form measure along the self-motion: move the hand angle and
  // re-solve the upper arm and forearm (two-link inverse kinematics on the same elbow branch)
  Eigen::Vector3d mo;
  for (int k = 0; k < 3; ++k) mo[k] = opt.q[rm.actuated[static_cast<std::size_t>(k)]];
  const Eigen::Vector3d po = directions(mo);
  const Eigen::Vector2d target(p0.x(), p0.z());
  const double branch = std::sin(po[1] - po[0]) > 0 ? 1 : -1;
  auto measure_at_hand = [&](double hand) {
    const Eigen::Vector2d wrist = target - L3 * u(hand);
    const double r = wrist.norm();
    const double c = (r * r - L1 * L1 - L2 * L2) / (2 * L1 * L2);
    const double rel = branch * std::acos(std::max(-1.0, std::min(1.0, c)));
    const double a1 = std::atan2(wrist.y(), wrist.x()) - std::atan2(L2 * std::sin(rel), L1 + L2 * std::cos(rel));
    const Eigen::Vector3d m(a1, a1 + rel - M_PI, hand);
    return manipulability(closed_form_jacobian(m));
  };
  CHECK(measure_at_hand(po[2]) == Approx(opt.measure).epsilon(1e-8));
  for (double dh : {-0.05, -0.01, 0.01, 0.05}) CHECK(measure_at_hand(po[2] + dh) <= opt.measure + 1e-9);
  // not redundant: the 2-DOF arm for a planar position task
  const RigidLoopModel rm2(load_closed_link_urdf(kModels + "/parallel_2dof.urdf"));
  RigidLoopData d2(rm2);
  const int ee2 = end_effector(rm2);
  CHECK_THROWS_WITH(optimize_redundant_configuration(rm2, d2, assemble_arm(rm2, d2, Eigen::Vector2d(0.7, 2.4)), ee2, plane),
                    Catch::Contains("not redundant"));
}

TEST_CASE("parallel measures: autodiff gradient in motor coordinates equals differences through the assembly",
          "[parallel][gradient]") {
  const RigidLoopModel rm(load_closed_link_urdf(kModels + "/parallel_3dof.urdf"));
  RigidLoopData d(rm);
  const int ee = end_effector(rm);
  const Task plane = xz_plane();
  const Eigen::Vector3d motors(0.8, 2.6, 0.4);
  const Eigen::VectorXd q = assemble_arm(rm, d, motors);
  for (auto kind : {ManipulabilityKind::Yoshikawa, ManipulabilityKind::InverseCondition, ManipulabilityKind::HarmonicMean}) {
    const Eigen::VectorXd g = manipulability_gradient(rm, d, q, ee, kind, plane);
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;
      Eigen::Vector3d p = motors, n = motors;
      p[k] += h;
      n[k] -= h;
      const double fd = (manipulability(task_jacobian(rm, d, assemble_arm(rm, d, p), ee, plane), kind) -
                         manipulability(task_jacobian(rm, d, assemble_arm(rm, d, n), ee, plane), kind)) /
                        (2 * h);
      CHECK(g[k] == Approx(fd).epsilon(1e-5).margin(1e-8));
    }
  }
}
