// Models built programmatically for the C++ tests: random trees (every joint
// kind, random axes and placements, valid inertias) and serial chains.
#pragma once
#include <flexdyn/flexdyn.hpp>

#include <random>

namespace flexdyn_test {

inline flexdyn::Inertia random_inertia(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double a = 0.01 + 0.2 * U(rng), b = 0.01 + 0.2 * U(rng);
  const double c = std::abs(a - b) + 1e-3 + (a + b - std::abs(a - b) - 1e-3) * U(rng);
  const Eigen::Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
  const Eigen::Matrix3d I = R * Eigen::Vector3d(a, b, c).asDiagonal() * R.transpose();
  return flexdyn::Inertia(0.2 + 3.0 * U(rng), Eigen::Vector3d::Random() * 0.2, I);
}

inline flexdyn::SE3 random_placement(std::mt19937& rng) {
  (void)rng;
  return flexdyn::SE3(Eigen::Quaterniond::UnitRandom().toRotationMatrix(), Eigen::Vector3d::Random() * 0.5);
}

/// A random tree of n joints; with floating = true the first joint is a free flyer.
inline flexdyn::Model random_tree(int n, unsigned seed, bool floating) {
  std::mt19937 rng(seed);
  std::srand(seed);
  flexdyn::Model model;
  model.name = "random_tree";
  using flexdyn::JointType;
  const JointType kinds[] = {JointType::Revolute, JointType::Revolute, JointType::RevoluteUnbounded,
                             JointType::Prismatic};
  for (int i = 1; i <= n; ++i) {
    // any joint on the path to the last added one keeps the depth-first order
    const std::vector<int> path = model.support(i - 1);
    const int first = (floating && i > 1) ? 1 : 0;
    const int parent = path[std::uniform_int_distribution<int>(first, static_cast<int>(path.size()) - 1)(rng)];
    JointType t = kinds[std::uniform_int_distribution<int>(0, 3)(rng)];
    if (floating && i == 1) t = JointType::FreeFlyer;
    Eigen::Vector3d axis = Eigen::Vector3d::Random().normalized();
    if (i % 3 == 0) axis = Eigen::Vector3d::Unit(i % 2 == 0 ? 2 : 0);
    const int id = model.add_joint(parent, flexdyn::JointModelTpl<double>::make(t, axis),
                                   random_placement(rng), "joint" + std::to_string(i));
    model.append_body(id, random_inertia(rng));
    flexdyn::FrameTpl<double> f;
    f.name = "body" + std::to_string(i);
    f.parent_joint = id;
    f.placement = random_placement(rng);
    f.type = flexdyn::FrameType::Body;
    model.add_frame(f);
  }
  return model;
}

/// A serial chain of n revolute joints with random axes, placements and inertias.
inline flexdyn::Model random_revolute_chain(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::srand(seed);
  flexdyn::Model rigid;
  for (int i = 1; i <= n; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Random().normalized();
    const int id = rigid.add_joint(i - 1, flexdyn::JointModelTpl<double>::make(flexdyn::JointType::Revolute, axis),
                                   random_placement(rng), "j" + std::to_string(i));
    rigid.append_body(id, random_inertia(rng));
  }
  return rigid;
}

/// Every joint of `rigid` compliant with the same parameters.
inline flexdyn::CompliantModel all_compliant(const flexdyn::Model& rigid, const flexdyn::CompliantJointParams& p) {
  const auto n = static_cast<std::size_t>(rigid.njoints);
  return flexdyn::CompliantModel(rigid, std::vector<bool>(n, true), std::vector<flexdyn::CompliantJointParams>(n, p));
}

/// Serial chain of n revolute joints, axes alternating z and y, links 0.3 m along x.
inline flexdyn::Model serial_chain(int n) {
  flexdyn::Model model;
  for (int i = 1; i <= n; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(i % 2 ? 2 : 1);
    const flexdyn::SE3 X(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i == 1 ? 0.0 : 0.3, 0, 0));
    const int id = model.add_joint(i - 1, flexdyn::JointModelTpl<double>::make(flexdyn::JointType::Revolute, axis),
                                   X, "j" + std::to_string(i));
    model.append_body(id, flexdyn::Inertia(1.0, Eigen::Vector3d(0.15, 0, 0),
                                           Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal()));
  }
  return model;
}

inline Eigen::MatrixXd random_matrix(int rows, int cols, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  return Eigen::MatrixXd::NullaryExpr(rows, cols, [&]() { return U(rng); });
}

inline Eigen::VectorXd random_vector(int n, std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> U(-scale, scale);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = U(rng);
  return x;
}

/// The seed arm (models/seed_elbow_6dof.urdf, Table 8.2) without dampers and backlash: an
/// energy-conserving system.
inline flexdyn::CompliantModel undamped_seed_arm() {
  const flexdyn::CompliantModel cm = flexdyn::load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf");
  std::vector<flexdyn::CompliantJointParams> p = cm.params;
  for (auto& pj : p) {
    pj.B_t.setZero();
    pj.B_r.setZero();
    pj.rotor_damping = 0;
    pj.backlash = 0;
  }
  return flexdyn::CompliantModel(cm.rigid, cm.compliant, p);
}

/// Adds a body frame named `name` on joint `joint` (contacts are attached to frames).
inline void add_body_frame(flexdyn::Model& model, const std::string& name, int joint) {
  flexdyn::FrameTpl<double> f;
  f.name = name;
  f.parent_joint = joint;
  f.type = flexdyn::FrameType::Body;
  model.add_frame(f);
}

/// A point contact `name` at `point` of `frame` against the ground z = 0 (friction mu).
inline flexdyn::Contact ground_point(const std::string& name, const std::string& frame, const Eigen::Vector3d& point,
                                     double mu) {
  flexdyn::Contact c;
  c.name = name;
  c.frame = frame;
  c.point = point;
  c.friction = mu;
  return c;
}

/// CVODE (BDF) at tight tolerances: for tests that compare a simulation with a closed form.
inline flexdyn::SimulationOptions tight_cvode(double rtol = 1e-10, double atol = 1e-12) {
  flexdyn::SimulationOptions o;
  o.method = flexdyn::SimulationOptions::Method::CvodeBdf;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

}  // namespace flexdyn_test

