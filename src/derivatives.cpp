// RNEA and ABA derivatives through the Dual scalar (see algorithm/derivatives.hpp).
#include "flexdyn/algorithm/derivatives.hpp"

#include "flexdyn/algorithm/aba.hpp"
#include "flexdyn/algorithm/rnea.hpp"

namespace flexdyn {
namespace {

using VecDual = VectorX<Dual>;

VecDual seeded(const Eigen::VectorXd& x, Eigen::Index k) {
  VecDual d(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) d[i] = Dual(x[i], i == k ? 1.0 : 0.0);
  return d;
}

/// Columns of d f(x0, x1, x2) / d x_arg, f one of the Dual algorithms.
template <typename F>
Eigen::MatrixXd sweep(F&& f, const Eigen::VectorXd* x[3], int arg, Eigen::Index rows) {
  Eigen::MatrixXd J(rows, x[arg]->size());
  VecDual in[3] = {seeded(*x[0], -1), seeded(*x[1], -1), seeded(*x[2], -1)};
  for (Eigen::Index k = 0; k < x[arg]->size(); ++k) {
    in[arg] = seeded(*x[arg], k);
    const VecDual& out = f(in[0], in[1], in[2]);
    for (Eigen::Index r = 0; r < rows; ++r) J(r, k) = out[r].deriv();
  }
  return J;
}

}  // namespace

AutodiffWorkspace::AutodiffWorkspace(const Model& m) : model(m.cast<Dual>()), data(model) {}

RneaDerivatives rnea_derivatives(AutodiffWorkspace& ws, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v, const Eigen::VectorXd& a) {
  const Eigen::VectorXd* x[3] = {&q, &v, &a};
  auto f = [&](const VecDual& qd, const VecDual& vd, const VecDual& ad) -> const VecDual& {
    return rnea(ws.model, ws.data, qd, vd, ad);
  };
  const Eigen::Index nv = ws.model.nv;
  detail::check_size<double>(q, ws.model.nq, "q", "rnea_derivatives");
  return {sweep(f, x, 0, nv), sweep(f, x, 1, nv), sweep(f, x, 2, nv)};
}

AbaDerivatives aba_derivatives(AutodiffWorkspace& ws, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& v, const Eigen::VectorXd& tau) {
  const Eigen::VectorXd* x[3] = {&q, &v, &tau};
  auto f = [&](const VecDual& qd, const VecDual& vd, const VecDual& td) -> const VecDual& {
    return aba(ws.model, ws.data, qd, vd, td);
  };
  const Eigen::Index nv = ws.model.nv;
  detail::check_size<double>(q, ws.model.nq, "q", "aba_derivatives");
  return {sweep(f, x, 0, nv), sweep(f, x, 1, nv), sweep(f, x, 2, nv)};
}

}  // namespace flexdyn
