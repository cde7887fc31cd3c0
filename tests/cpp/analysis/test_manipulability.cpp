// Jacobian performance measures: closed forms, rank formula of the stochastic singularity
// measure, invariances, quadrature against Monte Carlo, gradients against finite differences,
// finiteness at singularities, the dynamic ellipsoid's shift against ABA.
#include <catch2/catch.hpp>

#include "test_models.hpp"

using namespace flexdyn;

namespace {

const ManipulabilityKind kinds[] = {ManipulabilityKind::Yoshikawa, ManipulabilityKind::InverseCondition,
                                    ManipulabilityKind::MinSingular, ManipulabilityKind::HarmonicMean};

const Task XZ(std::vector<int>{0, 2});  // the planar arm moves in the xz plane

Eigen::MatrixXd planar_jacobian(const Model& m, Data& d, double q1, double q2) {
  return task_jacobian(m, d, Eigen::Vector2d(q1, q2), m.frame_id("tool"), XZ);
}

}  // namespace

TEST_CASE("planar 2R arm: w = l1 l2 |sin q2|, zero and finite at the singularity", "[manipulability]") {
  const Model m = load_urdf(FLEXDYN_MODELS_DIR "/planar_2r.urdf");  // l1 = 1, l2 = 0.5
  Data d(m);
  for (double q2 : {-2.5, -1.0, 0.3, 1.2, 3.0}) {
    const Eigen::MatrixXd J = planar_jacobian(m, d, 0.7, q2);
    CHECK(manipulability(J) == Approx(1.0 * 0.5 * std::abs(std::sin(q2))).epsilon(1e-12));
  }
  const Eigen::MatrixXd Js = planar_jacobian(m, d, 0.4, 0.0);
  for (auto k : kinds) {
    const double w = manipulability(Js, k);
    CHECK(std::isfinite(w));
    CHECK(w == Approx(0.0).margin(1e-12));
  }
  CHECK(std::isinf(manipulability(Js, ManipulabilityKind::Condition)));
  CHECK(stochastic_singularity_measure(Js) == Approx(0.5));  // (m - r) / m = 1/2
  CHECK(stochastic_singularity_measure(planar_jacobian(m, d, 0.4, 1.0)) == Approx(0.0).margin(1e-14));
  // damped least squares: E_s = mean of lambda^2 / (s^2 + lambda^2); -> exact value as lambda -> 0
  const Eigen::MatrixXd Jn = planar_jacobian(m, d, 0.4, 0.05);
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(Jn).singularValues();
  const double lam = 0.1;
  CHECK(stochastic_singularity_measure(Jn, Eigen::MatrixXd(), 1e-10, lam) ==
        Approx(0.5 * (lam * lam / (sv[0] * sv[0] + lam * lam) + lam * lam / (sv[1] * sv[1] + lam * lam))));
  CHECK(stochastic_singularity_measure(Js, Eigen::MatrixXd(), 1e-10, 1e-9) == Approx(0.5).epsilon(1e-6));
  const Ellipsoid e = manipulability_ellipsoid(Js);
  CHECK(e.rank == 1);
  CHECK(e.axes[1] == 0.0);
  CHECK(manipulability_gradient(m, Eigen::Vector2d(0.4, 0.0), m.frame_id("tool"), ManipulabilityKind::Yoshikawa, XZ)
            .allFinite());
}

TEST_CASE("E_s = (m - r) / m for random Jacobians of every rank, measures are invariant", "[manipulability]") {
  std::mt19937 rng(3);
  for (int m = 2; m <= 6; ++m)
    for (int r = 0; r <= m; ++r) {
      const int n = m + 2;
      const Eigen::MatrixXd J = flexdyn_test::random_matrix(m, r, rng) * flexdyn_test::random_matrix(r, n, rng);
      CHECK(stochastic_singularity_measure(J.size() ? J : Eigen::MatrixXd::Zero(m, n)) ==
            Approx(double(m - r) / m).margin(1e-12));
    }
  // rotating the base frame (J -> R J) and reordering the joints (J -> J P) change nothing
  const Eigen::MatrixXd J = flexdyn_test::random_matrix(3, 5, rng);
  const Eigen::Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
  Eigen::PermutationMatrix<Eigen::Dynamic> P(5);
  P.indices() << 3, 0, 4, 1, 2;
  for (auto k : kinds) {
    const double w = manipulability(J, k);
    CHECK(manipulability(R * J, k) == Approx(w).epsilon(1e-12));
    CHECK(manipulability(J * P, k) == Approx(w).epsilon(1e-12));
  }
  CHECK(manipulability(flexdyn_test::random_matrix(4, 3, rng)) == 0.0);  // more task rows than joints
  CHECK(stochastic_singularity_measure(flexdyn_test::random_matrix(4, 3, rng)) == Approx(0.25));
  CHECK_THROWS_AS(manipulability(Eigen::MatrixXd::Constant(2, 3, std::nan(""))), ArgumentError);
}

TEST_CASE("direction quadrature agrees with Monte Carlo, the deviation family's limits", "[manipulability][stochastic]") {
  const Eigen::Vector3d e = Eigen::Vector3d(1, 2, 2).normalized();
  auto density = [&](const Eigen::VectorXd& x) { return std::exp(3.0 * e.dot(x)); };
  double err = 0;
  const Eigen::MatrixXd S = direction_second_moment(3, density, 1e-9, &err);
  CHECK(err < 1e-9);
  CHECK(S.trace() == Approx(1.0).epsilon(1e-12));
  // Monte Carlo by rejection sampling; each entry of x x^T is bounded by 1, so 5 sigma < 5 / sqrt(N)
  std::mt19937 rng(7);
  std::normal_distribution<double> N01;
  std::uniform_real_distribution<double> U(0, 1);
  const int N = 200000;
  Eigen::Matrix3d mc = Eigen::Matrix3d::Zero();
  int accepted = 0;
  while (accepted < N) {
    Eigen::Vector3d x(N01(rng), N01(rng), N01(rng));
    x.normalize();
    if (U(rng) * std::exp(3.0) > density(x)) continue;
    mc += x * x.transpose();
    ++accepted;
  }
  mc /= N;
  CHECK((mc - S).cwiseAbs().maxCoeff() < 5.0 / std::sqrt(double(N)));
  // deviation family: g = 0 is the uniform density, large g concentrates on e
  CHECK((deviation_second_moment(e, 0.0) - Eigen::Matrix3d::Identity() / 3).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((deviation_second_moment(e, 50.0, 1e-6) - e * e.transpose()).cwiseAbs().maxCoeff() < 1e-3);
  // a direction density changes E_s: a rank-2 Jacobian whose lost direction is e
  Eigen::MatrixXd J(3, 3);
  const Eigen::Vector3d a = e.unitOrthogonal(), b = e.cross(a);
  J << a, b, Eigen::Vector3d::Zero();  // columns: the arm reaches span{a, b}, never e
  CHECK(stochastic_singularity_measure(J) == Approx(1.0 / 3));
  CHECK(stochastic_singularity_measure(J, S) == Approx(e.dot(S * e)).epsilon(1e-10));
  CHECK(e.dot(S * e) > 0.5);  // the density favours e, so the lost direction costs more
  CHECK_THROWS_AS(direction_second_moment(4, density), ArgumentError);
  CHECK_THROWS_AS(direction_second_moment(2, [](const Eigen::VectorXd&) { return -1.0; }), ArgumentError);
}

TEST_CASE("gradients of the measures equal central finite differences", "[manipulability][gradient]") {
  const Model m = flexdyn_test::serial_chain(4);
  Data d(m);
  const int tool = m.nframes() - 1;
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = flexdyn_test::random_vector(4, rng);
    for (const Task& task : {Task(TaskSpace::Translational), Task(std::vector<int>{0, 1, 5}, 0.5)}) {
      for (auto k : kinds) {
        const Eigen::VectorXd g = manipulability_gradient(m, q, tool, k, task);
        for (int i = 0; i < 4; ++i) {
          const double h = 1e-6;
          Eigen::VectorXd qp = q, qm = q;
          qp[i] += h;
          qm[i] -= h;
          const double fd = (manipulability(task_jacobian(m, d, qp, tool, task), k) -
                             manipulability(task_jacobian(m, d, qm, tool, task), k)) / (2 * h);
          CHECK(g[i] == Approx(fd).epsilon(1e-5).margin(1e-8));
        }
      }
    }
  }
}

TEST_CASE("dynamic manipulability: J M^-1 and the shift b = J_dot v - J M^-1 h", "[manipulability][dynamic]") {
  const Model m = load_urdf(FLEXDYN_MODELS_DIR "/planar_2r.urdf");
  Data d(m);
  const Eigen::Vector2d q(0.3, 1.1), v(0.7, -0.4);
  const int tool = m.frame_id("tool");
  const DynamicManipulability dm = dynamic_manipulability(m, d, q, v, tool, XZ);
  const Eigen::MatrixXd J = task_jacobian(m, d, q, tool, XZ);
  const Eigen::MatrixXd M = crba(m, d, q);
  CHECK((dm.JMinv - J * M.inverse()).cwiseAbs().maxCoeff() < 1e-12);
  // with zero torque the tool accelerates by b: J aba(q, v, 0) + J_dot v (J_dot by differences)
  const Eigen::VectorXd qdd = aba(m, d, q, v, Eigen::Vector2d::Zero());
  const double h = 1e-6;
  const Eigen::MatrixXd Jdot = (task_jacobian(m, d, q + h * v, tool, XZ) -
                                task_jacobian(m, d, q - h * v, tool, XZ)) / (2 * h);
  const Eigen::VectorXd expected = J * qdd + Jdot * v;
  CHECK((dm.ellipsoid.center - expected).cwiseAbs().maxCoeff() < 1e-7);
  CHECK(dm.measure == Approx(std::sqrt((dm.JMinv * dm.JMinv.transpose()).determinant())).epsilon(1e-10));
}

TEST_CASE("stochastic manipulability: the uniform average is s1 s2 / AGM(s1, s2)", "[manipulability][stochastic]") {
  auto agm = [](double a, double b) {
    for (int k = 0; k < 60; ++k) {
      const double an = 0.5 * (a + b), bn = std::sqrt(a * b);
      a = an;
      b = bn;
    }
    return a;
  };
  Model m = load_urdf(FLEXDYN_MODELS_DIR "/planar_2r.urdf");
  Data d(m);
  const Eigen::MatrixXd J = planar_jacobian(m, d, 0.3, 1.2);
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
  double err = 0;
  CHECK(stochastic_manipulability(J, nullptr, 1e-10, 1e-10, &err) == Approx(s[0] * s[1] / agm(s[0], s[1])).epsilon(1e-9));
  CHECK(err < 1e-10);
  // a density favouring the major axis raises it; at the singularity it is 0
  const Eigen::Vector2d u0 = Eigen::JacobiSVD<Eigen::MatrixXd>(J, Eigen::ComputeFullU).matrixU().col(0);
  auto major = [&](const Eigen::VectorXd& x) { return std::exp(5 * std::pow(u0.dot(x), 2)); };
  CHECK(stochastic_manipulability(J, major) > stochastic_manipulability(J));
  CHECK(stochastic_manipulability(planar_jacobian(m, d, 0.3, 0.0)) == 0.0);
  // the dynamic version without gravity or velocity is the same average for J M^-1
  m.gravity.setZero();
  Data d0(m);
  const DynamicManipulability dm = dynamic_manipulability(m, d0, Eigen::Vector2d(0.3, 1.2), Eigen::Vector2d::Zero(),
                                                          m.frame_id("tool"), XZ);
  const Eigen::VectorXd sd = dm.ellipsoid.axes;
  CHECK(stochastic_dynamic_manipulability(dm, nullptr, 1e-10) == Approx(sd[0] * sd[1] / agm(sd[0], sd[1])).epsilon(1e-8));
  // with gravity the shifted ellipsoid reaches less in some directions, more in others; stays finite
  const Model mg = load_urdf(FLEXDYN_MODELS_DIR "/planar_2r.urdf");
  Data dg(mg);
  const DynamicManipulability dmg = dynamic_manipulability(mg, dg, Eigen::Vector2d(0.3, 1.2), Eigen::Vector2d::Zero(),
                                                           mg.frame_id("tool"), XZ);
  const double eg = stochastic_dynamic_manipulability(dmg);
  CHECK(std::isfinite(eg));
  CHECK(eg >= 0);
  CHECK(eg <= dmg.ellipsoid.axes[0] + dmg.ellipsoid.center.norm());
}

TEST_CASE("gradients of the dynamic and stochastic measures equal central finite differences",
          "[manipulability][gradient][stochastic][dynamic]") {
  Model m = flexdyn_test::serial_chain(4);
  m.gravity.setZero();  // keeps the dynamic ellipsoid's centre inside it: a smooth stochastic integrand
  Data d(m);
  const int tool = m.nframes() - 1;
  std::mt19937 rng(13);
  const Task task(TaskSpace::Translational);
  const Task plane(std::vector<int>{0, 1});
  auto density = [](const Eigen::VectorXd& x) { return 1.0 + 0.5 * x[0] * x[0]; };
  for (int trial = 0; trial < 2; ++trial) {
    const Eigen::VectorXd q = flexdyn_test::random_vector(4, rng), v = 0.1 * flexdyn_test::random_vector(4, rng);
    const Eigen::VectorXd gd = dynamic_manipulability_gradient(m, q, v, tool, task);
    const Eigen::VectorXd ge = stochastic_singularity_measure_gradient(m, q, tool, plane, Eigen::MatrixXd(), 0.2);
    const Eigen::VectorXd gs = stochastic_manipulability_gradient(m, q, tool, plane, density, 1e-8);
    const Eigen::VectorXd gsd = stochastic_dynamic_manipulability_gradient(m, q, v, tool, plane, nullptr, 1e-8);
    CHECK(stochastic_singularity_measure_gradient(m, q, tool, plane).cwiseAbs().maxCoeff() == 0.0);  // piecewise constant
    for (int i = 0; i < 4; ++i) {
      const double h = 1e-6;
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      auto diff = [&](const std::function<double(const Eigen::VectorXd&)>& f) { return (f(qp) - f(qm)) / (2 * h); };
      const double fd_d = diff([&](const Eigen::VectorXd& x) {
        return dynamic_manipulability(m, d, x, v, tool, task).measure;
      });
      const double fd_e = diff([&](const Eigen::VectorXd& x) {
        return stochastic_singularity_measure(task_jacobian(m, d, x, tool, plane), Eigen::MatrixXd(), 1e-10, 0.2);
      });
      const double fd_s = diff([&](const Eigen::VectorXd& x) {
        return stochastic_manipulability(task_jacobian(m, d, x, tool, plane), density, 1e-10);
      });
      const double fd_sd = diff([&](const Eigen::VectorXd& x) {
        return stochastic_dynamic_manipulability(dynamic_manipulability(m, d, x, v, tool, plane), nullptr, 1e-10);
      });
      CHECK(gd[i] == Approx(fd_d).epsilon(1e-5).margin(1e-8));
      CHECK(ge[i] == Approx(fd_e).epsilon(1e-5).margin(1e-8));
      CHECK(gs[i] == Approx(fd_s).epsilon(1e-4).margin(1e-7));
      CHECK(gsd[i] == Approx(fd_sd).epsilon(1e-4).margin(1e-6));
    }
  }
}
