// Loads a URDF and checks its dynamics at a random configuration: one table row per robot (what it
// is, the gravity torques, the mass matrix, the forward dynamics inverting the inverse dynamics, the
// tool Jacobian's conditioning, the time per call).
// Usage: flexdyn_demo [robot.urdf ...] [--floating-base] [--header] [--verbose]
#include <flexdyn/flexdyn.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <chrono>
#include <cstdio>
#include <iostream>

namespace {

template <typename F>
double microseconds_per_call(F&& f) {
  using clock = std::chrono::steady_clock;
  double best = 1e300;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = clock::now();
    for (int k = 0; k < 200; ++k) f();
    best = std::min(best, std::chrono::duration<double, std::micro>(clock::now() - t0).count() / 200);
  }
  return best;
}

void header() {
  std::printf("%-22s %-8s %4s %4s %8s %12s %10s %13s %-16s %9s %6s %6s %6s\n", "robot", "base", "nq", "nv", "mass kg",
              "max|g| N m", "cond(M)", "|aba(rnea)-a|", "tip frame", "tip s/s", "rnea", "aba", "crba");
  std::printf("%-22s %-8s %4s %4s %8s %12s %10s %13s %-16s %9s %6s %6s %6s\n", "", "", "", "", "", "", "", "", "",
              "min/max", "us", "us", "us");
}

int run(const std::string& path, bool floating, bool verbose) {
  const flexdyn::Model model = flexdyn::load_urdf(path, floating);
  flexdyn::Data data(model);
  double mass = 0;
  for (const auto& I : model.inertias) mass += I.mass;
  std::mt19937 rng(42);
  const Eigen::VectorXd q = flexdyn::random_configuration(model, rng);
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(model.nv, 0.5), a = Eigen::VectorXd::Constant(model.nv, 1.0);
  const Eigen::VectorXd g = flexdyn::generalized_gravity(model, data, q);
  const Eigen::MatrixXd M = flexdyn::crba(model, data, q);
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues();
  const Eigen::VectorXd tau = flexdyn::rnea(model, data, q, v, a);
  const double residual = (flexdyn::aba(model, data, q, v, tau) - a).cwiseAbs().maxCoeff();
  flexdyn::compute_joint_jacobians(model, data, q);
  const int tip = model.nframes() - 1;
  Eigen::MatrixXd J(6, model.nv);
  flexdyn::frame_jacobian(model, data, tip, flexdyn::ReferenceFrame::LocalWorldAligned, J);
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(J.topRows(3)).singularValues();
  const double t_rnea = microseconds_per_call([&] { flexdyn::rnea(model, data, q, v, a); });
  const double t_aba = microseconds_per_call([&] { flexdyn::aba(model, data, q, v, tau); });
  const double t_crba = microseconds_per_call([&] { flexdyn::crba(model, data, q); });
  std::string name = model.name.empty() ? path : model.name;
  if (name.size() > 22) name = name.substr(0, 21) + "~";
  std::string frame = model.frames[tip].name;
  if (frame.size() > 16) frame = frame.substr(0, 15) + "~";
  std::printf("%-22s %-8s %4d %4d %8.2f %12.3g %10.3g %13.1e %-16s %9.2g %6.2f %6.2f %6.2f\n", name.c_str(),
              floating ? "floating" : "fixed", model.nq, model.nv, mass, g.cwiseAbs().maxCoeff(),
              ev.maxCoeff() / ev.minCoeff(), residual, frame.c_str(), s.size() ? s.minCoeff() / s.maxCoeff() : 0.0,
              t_rnea, t_aba, t_crba);
  if (verbose) {
    const Eigen::IOFormat fmt(6, 0, ", ", "\n", "    [", "]");
    std::cout << "  " << path << "\n  joints:";
    for (int i = 1; i < model.njoints; ++i)
      std::cout << " " << model.names[i] << "(" << flexdyn::joint_type_name(model.joints[i].type) << ")";
    std::cout << "\n  q:\n" << q.transpose().format(fmt) << "\n  g(q):\n" << g.transpose().format(fmt)
              << "\n  rnea(q, v = 0.5, a = 1):\n" << tau.transpose().format(fmt) << "\n  diag M:\n"
              << M.diagonal().transpose().format(fmt) << "\n";
    for (const auto& w : model.warnings) std::cout << "  warning: " << w << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  bool floating = false, with_header = false, verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--floating-base") floating = true;
    else if (a == "--header") with_header = true;
    else if (a == "--verbose") verbose = true;
    else paths.push_back(a);
  }
  if (paths.empty()) {
    paths.push_back(FLEXDYN_DEFAULT_MODEL);
    with_header = true;
  }
  if (with_header) header();
  try {
    for (const auto& p : paths) run(p, floating, verbose);
  } catch (const flexdyn::Error& e) {
    std::cerr << "flexdyn_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
