// Loads a URDF and prints its dynamics quantities at the neutral and at a
// random configuration.  Usage: flexdyn_demo [robot.urdf] [--floating-base]
#include <flexdyn/flexdyn.hpp>

#include <Eigen/SVD>
#include <iomanip>
#include <iostream>

int main(int argc, char** argv) {
  std::string path = FLEXDYN_DEFAULT_MODEL;
  bool floating = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--floating-base") floating = true;
    else path = a;
  }
  try {
    const flexdyn::Model model = flexdyn::load_urdf(path, floating);
    flexdyn::Data data(model);
    std::cout << std::setprecision(6) << "model '" << model.name << "' from " << path << "\n"
              << "  nq = " << model.nq << ", nv = " << model.nv << ", joints:";
    for (int i = 1; i < model.njoints; ++i)
      std::cout << " " << model.names[i] << "(" << flexdyn::joint_type_name(model.joints[i].type) << ")";
    std::cout << "\n  frames: " << model.nframes() << "\n";
    double total_mass = 0;
    for (const auto& I : model.inertias) total_mass += I.mass;
    std::cout << "  moving mass: " << total_mass << " kg\n";

    std::mt19937 rng(42);
    const Eigen::VectorXd q = flexdyn::random_configuration(model, rng);
    const Eigen::VectorXd v = Eigen::VectorXd::Constant(model.nv, 0.5);
    const Eigen::VectorXd a = Eigen::VectorXd::Constant(model.nv, 1.0);
    const Eigen::IOFormat fmt(6, 0, ", ", "\n", "    [", "]");
    std::cout << "  random q:\n" << q.transpose().format(fmt) << "\n";
    std::cout << "  gravity torque g(q):\n"
              << flexdyn::generalized_gravity(model, data, q).transpose().format(fmt) << "\n";
    std::cout << "  RNEA tau(q, v = 0.5, a = 1):\n"
              << flexdyn::rnea(model, data, q, v, a).transpose().format(fmt) << "\n";
    const Eigen::MatrixXd M = flexdyn::crba(model, data, q);
    std::cout << "  mass matrix diagonal:\n" << M.diagonal().transpose().format(fmt) << "\n";
    const Eigen::VectorXd tau = data.tau;
    const Eigen::VectorXd tau2 = flexdyn::rnea(model, data, q, v, a);
    const Eigen::VectorXd ddq = flexdyn::aba(model, data, q, v, tau2);
    std::cout << "  ABA(RNEA(a)) - a, max abs: " << (ddq - a).cwiseAbs().maxCoeff() << "\n";
    flexdyn::compute_joint_jacobians(model, data, q);
    const int tip = model.nframes() - 1;
    Eigen::MatrixXd J(6, model.nv);
    flexdyn::frame_jacobian(model, data, tip, flexdyn::ReferenceFrame::LocalWorldAligned, J);
    std::cout << "  frame '" << model.frames[tip].name << "' at "
              << data.oMf[tip].p.transpose().format(Eigen::IOFormat(6, 0, ", ", "", "[", "]"))
              << ", singular values of its translational Jacobian: "
              << Eigen::JacobiSVD<Eigen::MatrixXd>(J.topRows(3)).singularValues().transpose().format(
                     Eigen::IOFormat(6, 0, ", ", "", "[", "]"))
              << "\n";
  } catch (const flexdyn::Error& e) {
    std::cerr << "flexdyn_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
