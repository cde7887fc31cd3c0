// Spatial algebra against the explicit 6x6 matrix forms (RBDA §2).
#include <catch2/catch.hpp>

#include "test_models.hpp"

using namespace flexdyn;

namespace {
Matrix6<double> motion_matrix(const SE3& X) {  // [R, [p]R; 0, R]
  Matrix6<double> M = Matrix6<double>::Zero();
  M.topLeftCorner<3, 3>() = X.R;
  M.topRightCorner<3, 3>() = skew<double>(X.p) * X.R;
  M.bottomRightCorner<3, 3>() = X.R;
  return M;
}
Matrix6<double> cross_matrix(const Vector6<double>& m) {  // [w] [v]; 0 [w]
  Matrix6<double> C = Matrix6<double>::Zero();
  C.topLeftCorner<3, 3>() = skew<double>(m.tail<3>());
  C.topRightCorner<3, 3>() = skew<double>(m.head<3>());
  C.bottomRightCorner<3, 3>() = skew<double>(m.tail<3>());
  return C;
}
}  // namespace

TEST_CASE("SE3 actions equal their 6x6 matrices", "[spatial]") {
  std::mt19937 rng(1);
  for (int k = 0; k < 20; ++k) {
    const SE3 X = flexdyn_test::random_placement(rng);
    const Vector6<double> m = Vector6<double>::Random(), f = Vector6<double>::Random();
    const Matrix6<double> M = motion_matrix(X);
    CHECK((X.act_motion(m) - M * m).norm() < 1e-12);
    CHECK((X.act_inv_motion(m) - M.inverse() * m).norm() < 1e-12);
    CHECK((X.act_force(f) - M.inverse().transpose() * f).norm() < 1e-12);
    CHECK((X.act_inv_force(f) - M.transpose() * f).norm() < 1e-12);
    // power is frame independent
    CHECK(std::abs(X.act_motion(m).dot(X.act_force(f)) - m.dot(f)) < 1e-12);
    const SE3 Y = flexdyn_test::random_placement(rng);
    CHECK((motion_matrix(X * Y) - M * motion_matrix(Y)).norm() < 1e-12);
    CHECK((motion_matrix(X.act_inv(Y)) - M.inverse() * motion_matrix(Y)).norm() < 1e-12);
  }
}

TEST_CASE("cross products equal their matrices", "[spatial]") {
  const Vector6<double> a = Vector6<double>::Random(), b = Vector6<double>::Random();
  CHECK((motion_cross<double>(a, b) - cross_matrix(a) * b).norm() < 1e-12);
  CHECK((force_cross<double>(a, b) + cross_matrix(a).transpose() * b).norm() < 1e-12);
}

TEST_CASE("rigid-body inertia: action, sum, transform", "[spatial]") {
  std::mt19937 rng(2);
  std::srand(2);
  for (int k = 0; k < 20; ++k) {
    const Inertia A = flexdyn_test::random_inertia(rng), B = flexdyn_test::random_inertia(rng);
    const Vector6<double> m = Vector6<double>::Random();
    CHECK((A * m - A.matrix() * m).norm() < 1e-12);
    CHECK(((A + B).matrix() - (A.matrix() + B.matrix())).norm() < 1e-12);
    const SE3 X = flexdyn_test::random_placement(rng);
    const Matrix6<double> Minv = motion_matrix(X).inverse();
    const Matrix6<double> expected = Minv.transpose() * A.matrix() * Minv;
    CHECK((A.transformed(X).matrix() - expected).norm() < 1e-12);
    CHECK((transform_inertia_matrix(X, A.matrix()) - expected).norm() < 1e-12);
    // kinetic energy is frame independent
    CHECK(std::abs(m.dot(A * m) - X.act_motion(m).dot(A.transformed(X) * X.act_motion(m))) < 1e-12);
  }
}
