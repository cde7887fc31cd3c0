// The counting and the autodiff scalars run through the same algorithm code.
#include <catch2/catch.hpp>

#include "test_models.hpp"

using namespace flexdyn;
using flexdyn_test::random_tree;
using flexdyn_test::random_vector;

TEST_CASE("Counted records each kind of operation", "[scalar][counted]") {
  OpCountScope scope;
  const Counted a = 1.5, b = 2.0, c = 3.0, d = 4.0;
  const Counted r = a * b + c / d - sqrt(d) + sin(a) * cos(b) + atan2(a, b);
  const OpCounts n = scope.counts();
  CHECK(r.value() == Approx(1.5 * 2.0 + 0.75 - 2.0 + std::sin(1.5) * std::cos(2.0) + std::atan2(1.5, 2.0)));
  CHECK(n.mul == 2);
  CHECK(n.div == 1);
  CHECK(n.add == 3);
  CHECK(n.sub == 1);
  CHECK(n.sqrt == 1);
  CHECK(n.trig == 2);
  CHECK(n.invtrig == 1);
}

TEST_CASE("algorithms on Counted give the double results", "[scalar][counted]") {
  const Model model = random_tree(8, 61, true);
  Data data(model);
  const ModelTpl<Counted> cmodel = model.cast<Counted>();
  DataTpl<Counted> cdata(cmodel);
  std::mt19937 rng(3);
  const Eigen::VectorXd q = random_configuration(model, rng), v = random_vector(model.nv, rng),
                        a = random_vector(model.nv, rng);
  const VectorX<Counted> qc = q.cast<Counted>(), vc = v.cast<Counted>(), ac = a.cast<Counted>();
  OpCountScope scope;
  const VectorX<Counted> tc = rnea(cmodel, cdata, qc, vc, ac);
  CHECK(scope.counts().mul > 0);
  const Eigen::VectorXd t = rnea(model, data, q, v, a);
  for (int i = 0; i < model.nv; ++i) CHECK(tc[i].value() == Approx(t[i]).margin(1e-12));
  const VectorX<Counted> ddq = aba(cmodel, cdata, qc, vc, tc);
  for (int i = 0; i < model.nv; ++i) CHECK(ddq[i].value() == Approx(a[i]).margin(1e-9));
}

TEST_CASE("operation counts of RNEA and ABA are exactly linear in n on serial chains", "[scalar][counted]") {
  auto counts = [](int n, bool forward) {
    const ModelTpl<Counted> model = flexdyn_test::serial_chain(n).cast<Counted>();
    DataTpl<Counted> data(model);
    const VectorX<Counted> x = VectorX<Counted>::Constant(n, Counted(0.3));
    OpCountScope scope;
    if (forward) aba(model, data, x, x, x);
    else rnea(model, data, x, x, x);
    return scope.counts();
  };
  for (bool forward : {false, true}) {
    const OpCounts step = counts(3, forward) - counts(2, forward);
    for (int n = 4; n <= 14; ++n) CHECK(counts(n, forward) - counts(n - 1, forward) == step);
    CHECK(step.mul > 0);
    CHECK(step.trig == 2);  // one sin and one cos per revolute joint
  }
}

TEST_CASE("Dual derivatives of RNEA and ABA match central finite differences", "[scalar][autodiff]") {
  for (bool floating : {false, true}) {
    const Model model = random_tree(7, 71, floating);
    Data data(model);
    AutodiffWorkspace ws(model);
    std::mt19937 rng(12);
    const Eigen::VectorXd q = random_configuration(model, rng), v = random_vector(model.nv, rng),
                          a = random_vector(model.nv, rng);
    const RneaDerivatives dr = rnea_derivatives(ws, q, v, a);
    const Eigen::VectorXd tau = rnea(model, data, q, v, a);
    const AbaDerivatives da = aba_derivatives(ws, q, v, tau);
    const double h = 1e-6;
    for (int k = 0; k < model.nq; ++k) {  // with respect to each coordinate of q
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      const Eigen::VectorXd fd_r_p = rnea(model, data, qp, v, a);
      const Eigen::VectorXd fd_r = (fd_r_p - rnea(model, data, qm, v, a)) / (2 * h);
      CHECK((dr.dtau_dq.col(k) - fd_r).cwiseAbs().maxCoeff() < 1e-5 * (1 + fd_r.cwiseAbs().maxCoeff()));
      const Eigen::VectorXd fd_a_p = aba(model, data, qp, v, tau);
      const Eigen::VectorXd fd_a = (fd_a_p - aba(model, data, qm, v, tau)) / (2 * h);
      CHECK((da.dddq_dq.col(k) - fd_a).cwiseAbs().maxCoeff() < 1e-5 * (1 + fd_a.cwiseAbs().maxCoeff()));
    }
    for (int k = 0; k < model.nv; ++k) {
      Eigen::VectorXd vp = v, vm = v;
      vp[k] += h;
      vm[k] -= h;
      const Eigen::VectorXd fd_r_p = rnea(model, data, q, vp, a);
      const Eigen::VectorXd fd_r = (fd_r_p - rnea(model, data, q, vm, a)) / (2 * h);
      CHECK((dr.dtau_dv.col(k) - fd_r).cwiseAbs().maxCoeff() < 1e-5 * (1 + fd_r.cwiseAbs().maxCoeff()));
      const Eigen::VectorXd fd_a_p = aba(model, data, q, vp, tau);
      const Eigen::VectorXd fd_a = (fd_a_p - aba(model, data, q, vm, tau)) / (2 * h);
      CHECK((da.dddq_dv.col(k) - fd_a).cwiseAbs().maxCoeff() < 1e-5 * (1 + fd_a.cwiseAbs().maxCoeff()));
    }
    const Eigen::MatrixXd M = crba(model, data, q);
    CHECK((dr.dtau_da - M).cwiseAbs().maxCoeff() < 1e-10);
    CHECK((da.dddq_dtau * M - Eigen::MatrixXd::Identity(model.nv, model.nv)).cwiseAbs().maxCoeff() < 1e-8);
  }
}
