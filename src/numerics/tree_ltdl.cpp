// The LTDL factorization of a tree's joint-space inertia (numerics/tree_ltdl.hpp).
#include "tree_ltdl.hpp"

namespace flexdyn {
namespace detail {

std::vector<int> dof_parents(const Model& m) {
  std::vector<int> lambda(static_cast<std::size_t>(m.nv), -1);
  for (int i = 1; i < m.njoints; ++i) {
    const auto& j = m.joints[static_cast<std::size_t>(i)];
    const int p = m.parents[static_cast<std::size_t>(i)];
    const int before = p > 0 ? m.joints[static_cast<std::size_t>(p)].idx_v + m.joints[static_cast<std::size_t>(p)].nv() - 1 : -1;
    for (int k = 0; k < j.nv(); ++k) lambda[static_cast<std::size_t>(j.idx_v + k)] = k == 0 ? before : j.idx_v + k - 1;
  }
  return lambda;
}

bool tree_ltdl(Eigen::MatrixXd& H, const std::vector<int>& lambda) {
  const int n = static_cast<int>(H.rows());
  for (int k = n - 1; k >= 0; --k) {
    if (!(H(k, k) > 0)) return false;
    for (int i = lambda[static_cast<std::size_t>(k)]; i >= 0; i = lambda[static_cast<std::size_t>(i)]) {
      const double a = H(k, i) / H(k, k);
      for (int j = i; j >= 0; j = lambda[static_cast<std::size_t>(j)]) H(i, j) -= a * H(k, j);
      H(k, i) = a;
    }
  }
  return H(0, 0) > 0 || n == 0;
}

void tree_ltdl_solve(const Eigen::MatrixXd& LD, const std::vector<int>& lambda, Eigen::Ref<Eigen::MatrixXd> X) {
  const int n = static_cast<int>(LD.rows());
  for (Eigen::Index c = 0; c < X.cols(); ++c) {
    double* b = X.col(c).data();
    for (int k = n - 1; k >= 0; --k)  // L^T z = b
      if (b[k] != 0)
        for (int i = lambda[static_cast<std::size_t>(k)]; i >= 0; i = lambda[static_cast<std::size_t>(i)]) b[i] -= LD(k, i) * b[k];
    for (int k = 0; k < n; ++k) b[k] /= LD(k, k);
    for (int k = 0; k < n; ++k)  // L x = y
      for (int i = lambda[static_cast<std::size_t>(k)]; i >= 0; i = lambda[static_cast<std::size_t>(i)]) b[k] -= LD(k, i) * b[i];
  }
}

}  // namespace detail
}  // namespace flexdyn
