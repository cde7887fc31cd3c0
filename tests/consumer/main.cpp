// Loads a URDF through an installed flexdyn and checks ABA(RNEA(a)) = a.
#include <flexdyn/flexdyn.hpp>

#include <iostream>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const flexdyn::Model model = flexdyn::load_urdf(argv[1]);
  flexdyn::Data data(model);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(model.nq, 0.3);
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(model.nv, -0.2);
  const Eigen::VectorXd a = Eigen::VectorXd::Constant(model.nv, 0.7);
  const Eigen::VectorXd tau = flexdyn::rnea(model, data, q, v, a);
  const double err = (flexdyn::aba(model, data, q, v, tau) - a).norm();
  std::cout << "consumer: flexdyn " << FLEXDYN_VERSION << ", nv = " << model.nv << ", |aba(rnea(a)) - a| = " << err << "\n";
  return err < 1e-9 ? 0 : 1;
}
