// RNEA and ABA derivatives through the Dual scalar (see algorithm/derivatives.hpp).
#include "flexdyn/algorithm/derivatives.hpp"

#include <array>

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

/// The three Jacobians of an algorithm f(q, v, x) with nv outputs (x = a for RNEA, tau for ABA).
template <typename F>
std::array<Eigen::MatrixXd, 3> jacobians(AutodiffWorkspace& ws, F&& f, const Eigen::VectorXd& q,
                                         const Eigen::VectorXd& v, const Eigen::VectorXd& x,
                                         const char* fn) {
  detail::check_size<double>(q, ws.model.nq, "q", fn);
  const Eigen::VectorXd* in[3] = {&q, &v, &x};
  const Eigen::Index nv = ws.model.nv;
  return {sweep(f, in, 0, nv), sweep(f, in, 1, nv), sweep(f, in, 2, nv)};
}

RneaDerivatives rnea_derivatives(AutodiffWorkspace& ws, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v, const Eigen::VectorXd& a) {
  auto f = [&](const VecDual& qd, const VecDual& vd, const VecDual& ad) -> const VecDual& {
    return rnea(ws.model, ws.data, qd, vd, ad);
  };
  auto J = jacobians(ws, f, q, v, a, "rnea_derivatives");
  return {std::move(J[0]), std::move(J[1]), std::move(J[2])};
}

AbaDerivatives aba_derivatives(AutodiffWorkspace& ws, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& v, const Eigen::VectorXd& tau) {
  auto f = [&](const VecDual& qd, const VecDual& vd, const VecDual& td) -> const VecDual& {
    return aba(ws.model, ws.data, qd, vd, td);
  };
  auto J = jacobians(ws, f, q, v, tau, "aba_derivatives");
  return {std::move(J[0]), std::move(J[1]), std::move(J[2])};
}

}  // namespace flexdyn
