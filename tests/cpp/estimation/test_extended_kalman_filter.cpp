// The continuous-discrete extended Kalman filter (estimation/extended_kalman_filter.hpp): on a
// linear drivetrain it is the linear Kalman filter, whose discrete transition and process noise
// come here from the matrix exponential (Van Loan's block method, Eigen's MatrixFunctions); on the
// wiper with friction it tracks the true motion from a wrong start within its own 3-sigma bounds;
// and the refusals.
#include <catch2/catch.hpp>
#include <flexdyn/flexdyn.hpp>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <random>

#include "test_models.hpp"

using namespace flexdyn;
using Catch::Matchers::Contains;

namespace {

DrivetrainModel motor_and_load() {
  DrivetrainModel d;
  d.add_inertia("rotor", 0.01, FrictionLaw::coulomb_viscous(0.0, 0.02));
  d.add_inertia("load", 0.2);
  d.add_coupling("shaft", "rotor", "load", 50.0, 0.3, 4.0);
  d.add_motor("m", "rotor", 1.5, 0.2, 0.2);
  return d;
}

}  // namespace

TEST_CASE("EKF: on a linear drivetrain it is the linear Kalman filter", "[estimation]") {
  const DrivetrainModel d = motor_and_load();
  const int n = 4;
  const LinearSystem s = linearize(d, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(1));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(1, n);
  H(0, 1) = 1;  // the load's angle
  const Eigen::MatrixXd Q = Eigen::VectorXd::LinSpaced(n, 1e-4, 4e-4).asDiagonal();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 1e-6);
  Eigen::VectorXd x0(n);
  x0 << 0.1, -0.05, 0.0, 0.2;
  const Eigen::MatrixXd P0 = 1e-2 * Eigen::MatrixXd::Identity(n, n);
  ExtendedKalmanFilter ekf = ExtendedKalmanFilter::drivetrain(d, H, Q, R, x0, P0);
  // the linear filter: x_k+1 = Phi x_k + Gamma u, P_k+1 = Phi P Phi^T + Qd (Van Loan)
  const double dt = 0.01;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -s.A;
  M.topRightCorner(n, n) = Q;
  M.bottomRightCorner(n, n) = s.A.transpose();
  const Eigen::MatrixXd E = (M * dt).exp();
  const Eigen::MatrixXd Phi = E.bottomRightCorner(n, n).transpose();
  const Eigen::MatrixXd Qd = Phi * E.topRightCorner(n, n);
  Eigen::MatrixXd Mb = Eigen::MatrixXd::Zero(n + 1, n + 1);
  Mb.topLeftCorner(n, n) = s.A;
  Mb.topRightCorner(n, 1) = s.B;
  const Eigen::VectorXd Gamma = (Mb * dt).exp().topRightCorner(n, 1);
  Eigen::VectorXd x = x0;
  Eigen::MatrixXd P = P0;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 1e-3);
  double worst_x = 0, worst_P = 0;
  for (int k = 0; k < 100; ++k) {
    const double u = 3.0 * std::sin(0.2 * k);
    const Eigen::VectorXd y = Eigen::VectorXd::Constant(1, 0.01 * std::sin(0.1 * k) + noise(rng));
    ekf.step(dt, Eigen::VectorXd::Constant(1, u), y, 40);
    x = Phi * x + Gamma * u;
    P = Phi * P * Phi.transpose() + Qd;
    const Eigen::MatrixXd S = H * P * H.transpose() + R;
    const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
    x += K * (y - H * x);
    const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(n, n) - K * H;
    P = IKH * P * IKH.transpose() + K * R * K.transpose();
    worst_x = std::max(worst_x, (ekf.state() - x).cwiseAbs().maxCoeff());
    worst_P = std::max(worst_P, (ekf.covariance() - P).cwiseAbs().maxCoeff() / P.cwiseAbs().maxCoeff());
  }
  INFO("max |x_ekf - x_kf| " << worst_x << ", max relative |P_ekf - P_kf| " << worst_P);
  CHECK(worst_x < 1e-9);
  CHECK(worst_P < 1e-8);
  CHECK(ekf.time() == Approx(1.0));
}

TEST_CASE("EKF: on the wiper with friction it tracks the motion from a wrong start", "[estimation]") {
  const DrivetrainModel w = load_drivetrain(FLEXDYN_MODELS_DIR "/drivetrain/wiper.drivetrain");
  // the truth: simulated with event-based stick/slip under a sinusoidal voltage
  const double dt = 1e-3, T = 1.0;
  const int K = static_cast<int>(T / dt);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(K + 1, 0.0, T);
  auto volts = [](double time) { return 8.0 * std::sin(2 * M_PI * time); };
  CallbackController drive([&](double time, const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::VectorXd& u) {
    u = Eigen::VectorXd::Constant(1, volts(time));
  });
  const SimulationResult truth = simulate(w, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3), t, &drive,
                                          flexdyn_test::tight_cvode(1e-9, 1e-12));
  // measure the motor and blade angles (encoders), 1e-4 rad noise; the filter starts 0.05 rad off
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, 6);
  H(0, 0) = 1;
  H(1, 2) = 1;
  const double sr = 1e-4;
  const Eigen::MatrixXd R = sr * sr * Eigen::MatrixXd::Identity(2, 2);
  Eigen::VectorXd q_diag(6);
  q_diag << 1e-10, 1e-10, 1e-10, 1e-2, 1e-2, 1e-1;  // the friction's switch as process noise on the rates
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);
  x0[2] = 0.05;
  ExtendedKalmanFilter ekf = ExtendedKalmanFilter::drivetrain(w, H, q_diag.asDiagonal(), R, x0,
                                                              1e-2 * Eigen::MatrixXd::Identity(6, 6), 1e-2);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, sr);
  int outside = 0;
  double last_error = 0;
  for (int k = 1; k <= K; ++k) {
    Eigen::VectorXd y(2);
    y << truth.q(k, 0) + noise(rng), truth.q(k, 2) + noise(rng);
    ekf.step(dt, Eigen::VectorXd::Constant(1, volts(t[k - 1])), y);
    const double err = ekf.state()[5] - truth.v(k, 2);  // the blade's rate, not measured
    if (k > K / 4 && std::abs(err) > 3 * std::sqrt(ekf.covariance()(5, 5))) ++outside;
    last_error = std::abs(ekf.state()[2] - truth.q(k, 2));
  }
  INFO("blade rate outside 3 sigma at " << outside << " of " << 3 * K / 4 << " steps; final blade angle error " << last_error);
  CHECK(last_error < 5 * sr);
  CHECK(outside < 3 * K / 4 / 20);  // within 3 sigma at least 95 % of the time
}

TEST_CASE("EKF: on the exact compliant model it tracks a swinging arm from its encoders", "[estimation]") {
  CompliantJointParams p = CompliantJointParams::isotropic(1e5, 20, 5e3, 2);
  p.rotor_inertia = Eigen::Vector3d(0.02, 0.02, 0.03).asDiagonal();
  p.gear_ratio = 7.0;
  p.rotor_friction = FrictionLaw::coulomb_viscous(0.01, 1e-3);
  p.friction_epsilon = 0.05;
  const CompliantModel cm = flexdyn_test::all_compliant(flexdyn_test::random_revolute_chain(2, 61), p);
  const int nq = cm.nq(), nv = cm.nv();
  const double dt = 2e-3, T = 0.5;
  const int K = static_cast<int>(T / dt);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(K + 1, 0.0, T);
  const Eigen::VectorXd qr0 = Eigen::Vector2d(0.4, -0.3);
  const SimulationResult truth = simulate(cm, cm.undeformed_configuration(qr0), Eigen::VectorXd::Zero(nv), t, nullptr,
                                          flexdyn_test::tight_cvode(1e-9, 1e-12));
  // encoders on the rotors, and the links' positions (a tracker); the filter starts 0.03 rad off
  std::vector<int> rows;
  for (int i = 1; i <= 2; ++i) {
    rows.push_back(cm.augmented.joints[cm.rotor_joint[i]].idx_q);
    for (int k = 0; k < 3; ++k) rows.push_back(cm.augmented.joints[cm.link_joint[i]].idx_q + k);
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(static_cast<int>(rows.size()), nq + nv);
  for (std::size_t r = 0; r < rows.size(); ++r) H(static_cast<int>(r), rows[r]) = 1;
  const double sr = 1e-4;
  const Eigen::MatrixXd R = sr * sr * Eigen::MatrixXd::Identity(H.rows(), H.rows());
  Eigen::VectorXd q_diag = Eigen::VectorXd::Constant(nq + nv, 1e-10);
  q_diag.tail(nv).setConstant(1e-4);
  Eigen::VectorXd x0(nq + nv);
  x0 << cm.undeformed_configuration(qr0 + Eigen::Vector2d(0.03, 0.0)), Eigen::VectorXd::Zero(nv);
  ExtendedKalmanFilter ekf = ExtendedKalmanFilter::compliant(cm, H, q_diag.asDiagonal(), R, x0,
                                                             1e-3 * Eigen::MatrixXd::Identity(nq + nv, nq + nv));
  std::mt19937 rng(62);
  std::normal_distribution<double> noise(0.0, sr);
  const int iw = cm.augmented.joints[cm.link_joint[2]].idx_v + 3;  // link 2's angular velocity, not measured
  int outside = 0, checked = 0;
  double first_error = 0, last_error = 0, worst_norm = 0;
  for (int k = 1; k <= K; ++k) {
    Eigen::VectorXd y(H.rows());
    for (std::size_t r = 0; r < rows.size(); ++r) y[static_cast<int>(r)] = truth.q(k, rows[r]) + noise(rng);
    ekf.step(dt, Eigen::VectorXd::Zero(2), y);
    for (int i = 1; i <= 2; ++i)  // the mean keeps unit quaternions
      worst_norm = std::max(worst_norm, std::abs(ekf.state().segment<4>(cm.augmented.joints[cm.link_joint[i]].idx_q + 3).norm() - 1));
    const double err = (ekf.state().segment<3>(nq + iw) - truth.v.row(k).segment<3>(iw).transpose()).norm();
    if (k == 1) first_error = err;
    if (k > K / 4) {
      for (int a = 0; a < 3; ++a, ++checked)
        if (std::abs(ekf.state()[nq + iw + a] - truth.v(k, iw + a)) > 3 * std::sqrt(ekf.covariance()(nq + iw + a, nq + iw + a)))
          ++outside;
    }
    last_error = err;
  }
  INFO("link 2's angular velocity error " << first_error << " -> " << last_error << " rad/s; outside 3 sigma " << outside
                                          << " of " << checked << "; worst quaternion norm error " << worst_norm);
  CHECK(last_error < 0.1 * first_error);
  CHECK(outside < checked / 10);
  CHECK(worst_norm < 1e-12);
  for (int i = 1; i <= 2; ++i) {  // and P has no radial direction along them
    const int k = cm.augmented.joints[cm.link_joint[i]].idx_q + 3;
    const Eigen::Vector4d n = ekf.state().segment<4>(k);
    CHECK((ekf.covariance().middleCols<4>(k) * n).norm() < 1e-12 * ekf.covariance().norm());
  }
  // the filter's Jacobian against central differences of its own rates
  Eigen::VectorXd f, fp, fm;
  Eigen::MatrixXd F, F2;
  const Eigen::VectorXd x = ekf.state(), u = Eigen::VectorXd::Zero(2);
  ekf.rates(x, u, f, F);
  for (int c = 0; c < nq + nv; c += 5) {
    Eigen::VectorXd xp = x, xm = x;
    xp[c] += 1e-6;
    xm[c] -= 1e-6;
    ekf.rates(xp, u, fp, F2);
    ekf.rates(xm, u, fm, F2);
    CHECK(((fp - fm) / 2e-6 - F.col(c)).cwiseAbs().maxCoeff() < 1e-4 * (1 + F.col(c).cwiseAbs().maxCoeff()));
  }
  Eigen::VectorXd bad = x0;
  bad[cm.augmented.joints[cm.link_joint[1]].idx_q + 6] = 2.0;
  CHECK_THROWS_WITH(ExtendedKalmanFilter::compliant(cm, H, q_diag.asDiagonal(), R, bad,
                                                    1e-3 * Eigen::MatrixXd::Identity(nq + nv, nq + nv)),
                    Contains("quaternion"));
}

TEST_CASE("EKF: bad arguments and NaN measurements are refused by name", "[estimation]") {
  const DrivetrainModel d = motor_and_load();
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(1, 4), I4 = Eigen::MatrixXd::Identity(4, 4);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(4);
  CHECK_THROWS_WITH(ExtendedKalmanFilter::drivetrain(d, Eigen::MatrixXd::Identity(1, 3), I4, R, x0, I4),
                    Contains("H is 1 x 3"));
  CHECK_THROWS_WITH(ExtendedKalmanFilter::drivetrain(d, H, -I4, R, x0, I4), Contains("Q is not positive semidefinite"));
  CHECK_THROWS_WITH(ExtendedKalmanFilter::drivetrain(d, H, I4, Eigen::MatrixXd::Zero(1, 1), x0, I4),
                    Contains("R is not positive definite"));
  Eigen::MatrixXd asym = I4;
  asym(0, 1) = 0.5;
  CHECK_THROWS_WITH(ExtendedKalmanFilter::drivetrain(d, H, I4, R, x0, asym), Contains("P0 is not symmetric"));
  ExtendedKalmanFilter ekf = ExtendedKalmanFilter::drivetrain(d, H, I4, R, x0, I4);
  CHECK_THROWS_WITH(ekf.update(Eigen::VectorXd::Constant(1, std::nan(""))), Contains("y (the measurement)[0] is nan"));
  CHECK_THROWS_WITH(ekf.predict(0.0, Eigen::VectorXd::Zero(1)), Contains("dt = 0"));
  CHECK_THROWS_WITH(ekf.predict(0.1, Eigen::VectorXd::Zero(2)), Contains("u has size 2"));
}
