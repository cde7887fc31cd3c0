// linearize (analysis/linearization.hpp): a pendulum's A and B in closed form; a random revolute
// chain moving and the seed arm's small-deformation model against central differences of their
// forward dynamics; the refusals.
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>

#include <cmath>
#include <random>

#include "../test_models.hpp"

using namespace flexdyn;
using Catch::Matchers::Contains;

namespace {

/// Central differences of y' = (v, accel(q, v, u)) in (q, v, u).
template <typename Accel>
void central_differences(const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& u, Accel accel,
                         Eigen::MatrixXd& A, Eigen::MatrixXd& B, double h = 1e-6) {
  const Eigen::Index n = q.size(), nu = u.size();
  A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  B = Eigen::MatrixXd::Zero(2 * n, nu);
  A.topRightCorner(n, n).setIdentity();
  for (Eigen::Index c = 0; c < 2 * n + nu; ++c) {
    Eigen::VectorXd qp = q, qm = q, vp = v, vm = v, up = u, um = u;
    if (c < n) {
      qp[c] += h;
      qm[c] -= h;
    } else if (c < 2 * n) {
      vp[c - n] += h;
      vm[c - n] -= h;
    } else {
      up[c - 2 * n] += h;
      um[c - 2 * n] -= h;
    }
    const Eigen::VectorXd d = (accel(qp, vp, up) - accel(qm, vm, um)) / (2 * h);
    if (c < 2 * n) A.col(c).tail(n) = d;
    else B.col(c - 2 * n).tail(n) = d;
  }
}

}  // namespace

TEST_CASE("linearize: a pendulum's A = [0 1; -m g l cos(theta) / I 0], B = [0; 1 / I]", "[linearize]") {
  const double m = 2.0, l = 0.7, Ic = 0.01, I = Ic + m * l * l, g = 9.81;
  Model pend;
  const int j = pend.add_joint(0, JointModelTpl<double>::make(JointType::Revolute, Eigen::Vector3d::UnitY()), SE3(), "hinge");
  pend.append_body(j, Inertia(m, Eigen::Vector3d(0, 0, -l), Eigen::Matrix3d::Identity() * Ic));
  for (double theta : {0.0, 0.4, 2.0}) {
    const LinearSystem s = linearize(pend, Eigen::VectorXd::Constant(1, theta), Eigen::VectorXd::Constant(1, 1.5),
                                     Eigen::VectorXd::Constant(1, 0.3));
    CHECK(s.A(0, 0) == 0.0);
    CHECK(s.A(0, 1) == 1.0);
    CHECK(s.A(1, 0) == Approx(-m * g * l * std::cos(theta) / I).epsilon(1e-12));
    CHECK(s.A(1, 1) == Approx(0.0).margin(1e-12));
    CHECK(s.B(1, 0) == Approx(1.0 / I).epsilon(1e-12));
    CHECK(s.C.isIdentity(0.0));
    CHECK(s.D.isZero(0.0));
  }
}

TEST_CASE("linearize: a moving random revolute chain matches central differences of aba", "[linearize]") {
  const Model model = flexdyn_test::random_revolute_chain(5, 11);
  std::mt19937 rng(4);
  const Eigen::VectorXd q = flexdyn_test::random_vector(5, rng), v = flexdyn_test::random_vector(5, rng, 2.0),
                        tau = flexdyn_test::random_vector(5, rng, 3.0);
  const LinearSystem s = linearize(model, q, v, tau);
  Data d(model);
  Eigen::MatrixXd A, B;
  central_differences(q, v, tau, [&](const Eigen::VectorXd& qq, const Eigen::VectorXd& vv, const Eigen::VectorXd& uu) {
    return Eigen::VectorXd(aba(model, d, qq, vv, uu));
  }, A, B);
  CHECK((s.A - A).cwiseAbs().maxCoeff() <= 1e-6 * (1 + A.cwiseAbs().maxCoeff()));
  CHECK((s.B - B).cwiseAbs().maxCoeff() <= 1e-6 * (1 + B.cwiseAbs().maxCoeff()));
}

TEST_CASE("linearize: the seed arm's small-deformation model matches central differences", "[linearize]") {
  const SmallDeformationModel sm(load_compliant_urdf(FLEXDYN_MODELS_DIR "/seed_elbow_6dof.urdf"));
  std::mt19937 rng(9);
  Eigen::VectorXd x = sm.undeformed_state(flexdyn_test::random_vector(sm.n(), rng));
  x += flexdyn_test::random_vector(sm.nx(), rng, 1e-4);  // small deformations
  const Eigen::VectorXd xd = flexdyn_test::random_vector(sm.nx(), rng, 1e-2), u = flexdyn_test::random_vector(sm.nu(), rng);
  const LinearSystem s = linearize(sm, x, xd, u);
  SmallDeformationData d(sm);
  Eigen::MatrixXd A, B;
  central_differences(x, xd, u, [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& c) {
    return Eigen::VectorXd(small_deformation_forward_dynamics(sm, d, a, b, c));
  }, A, B, 1e-7);
  CHECK((s.A - A).cwiseAbs().maxCoeff() <= 1e-5 * (1 + A.cwiseAbs().maxCoeff()));
  CHECK((s.B - B).cwiseAbs().maxCoeff() <= 1e-5 * (1 + B.cwiseAbs().maxCoeff()));
  // the springs' stiffness shows: a deformation entry's own acceleration falls when it grows
  CHECK(A.bottomLeftCorner(sm.nx(), sm.nx()).cwiseAbs().maxCoeff() > 1e3);
}

TEST_CASE("linearize: joints that are not vector spaces and wrong sizes are refused by name", "[linearize][errors]") {
  Model ff;
  const int j = ff.add_joint(0, JointModelTpl<double>::make(JointType::FreeFlyer, Eigen::Vector3d::UnitZ()), SE3(), "base");
  ff.append_body(j, Inertia(1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[6] = 1;
  CHECK_THROWS_WITH(linearize(ff, q, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)), Contains("joint 'base'"));
  const Model chain = flexdyn_test::random_revolute_chain(3, 2);
  CHECK_THROWS_WITH(linearize(chain, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)),
                    Contains("q must be finite and of size 3"));
}
