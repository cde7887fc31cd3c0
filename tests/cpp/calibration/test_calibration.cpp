// Kinematic calibration (issue 18): DH conventions against each other and against the engine Model
// they convert to, the identification Jacobian against central differences, noise-free recovery
// with the unidentifiable combinations named, the covariance's calibration by Monte Carlo, robust
// losses against outliers, and bad input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <random>

#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/calibration/calibrate.hpp"
#include "flexdyn/calibration/dh_robot.hpp"
#include "test_models.hpp"

using namespace flexdyn;

namespace {

/// A random 6-joint standard-DH robot with general geometry (no parallel or intersecting axes by design).
DhRobot random_robot(std::mt19937& rng, DhConvention c = DhConvention::Standard) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<DhRow> rows;
  for (int i = 0; i < 6; ++i) rows.push_back({0.5 * U(rng), 0.1 + 0.2 * U(rng), 0.15 + 0.1 * U(rng), 1.2 * U(rng), 0.0});
  return DhRobot(rows, c, SE3(so3_exp<double>(Eigen::Vector3d(0.1, -0.2, 0.3)), Eigen::Vector3d(0.2, 0.1, 0.05)),
                 SE3(so3_exp<double>(Eigen::Vector3d(0.0, 0.3, 0.1)), Eigen::Vector3d(0.0, 0.02, 0.08)));
}

Eigen::MatrixXd random_samples(int K, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-M_PI, M_PI);
  Eigen::MatrixXd Q(K, n);
  for (int k = 0; k < K; ++k)
    for (int j = 0; j < n; ++j) Q(k, j) = U(rng);
  return Q;
}

Eigen::MatrixXd positions_of(const DhRobot& r, const Eigen::MatrixXd& Q) {
  Eigen::MatrixXd P(Q.rows(), 3);
  for (Eigen::Index k = 0; k < Q.rows(); ++k) P.row(k) = r.pose(Q.row(k).transpose()).p.transpose();
  return P;
}

/// The robot with every row parameter and the tool position moved by up to `size` (m, rad).
DhRobot perturbed(const DhRobot& r, double size, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-size, size);
  Eigen::VectorXd p = r.parameters();
  for (int i = 0; i < r.nrows(); ++i)
    for (int k = 0; k < 4; ++k) p[5 * i + k] += U(rng);
  for (int k = 0; k < 3; ++k) p[5 * r.nrows() + 6 + k] += U(rng);
  return r.with_parameters(p);
}

double max_position_difference(const DhRobot& a, const DhRobot& b, const Eigen::MatrixXd& Q) {
  return (positions_of(a, Q) - positions_of(b, Q)).rowwise().norm().maxCoeff();
}

}  // namespace

TEST_CASE("DH conventions: the products, the modified form of a standard robot, the engine Model", "[calibration]") {
  std::mt19937 rng(1);
  const DhRobot std_robot = random_robot(rng);
  const Eigen::VectorXd q = random_samples(1, 6, rng).row(0).transpose();
  // the standard product by hand (seed eq 2.1): Rz(theta) Tz(d) Tx(a) Rx(alpha)
  auto rot = [](int axis, double t) { return detail::rotation_about<double>(axis, t); };
  auto tr = [](int axis, double l) { return detail::translation_along<double>(axis, l); };
  SE3 T = std_robot.base;
  for (int i = 0; i < 6; ++i) {
    const DhRow& r = std_robot.rows[i];
    T = T * rot(2, r.theta_offset + q[i]) * tr(2, r.d) * tr(0, r.a) * rot(0, r.alpha);
  }
  T = T * std_robot.tool;
  const SE3 P = std_robot.pose(q);
  CHECK((P.p - T.p).norm() < 1e-14);
  CHECK((P.R - T.R).norm() < 1e-14);
  // the same robot in modified DH: row i = (alpha_{i-1}, a_{i-1}, theta_i, d_i), tool Tx(a_n) Rx(alpha_n) tool
  std::vector<DhRow> mod;
  for (int i = 0; i < 6; ++i) {
    const DhRow& r = std_robot.rows[i];
    DhRow m{r.theta_offset, r.d, i > 0 ? std_robot.rows[i - 1].a : 0.0, i > 0 ? std_robot.rows[i - 1].alpha : 0.0, 0};
    mod.push_back(m);
  }
  const DhRobot mod_robot(mod, DhConvention::Modified, std_robot.base,
                          tr(0, std_robot.rows[5].a) * rot(0, std_robot.rows[5].alpha) * std_robot.tool);
  const SE3 Pm = mod_robot.pose(q);
  CHECK((Pm.p - P.p).norm() < 1e-13);
  CHECK((Pm.R - P.R).norm() < 1e-13);
  // Hayati's beta = 0 is the plain convention; a beta tilts the next axis about y
  DhRobot hayati = std_robot;
  hayati.rows[2].beta = 0.01;
  CHECK((hayati.pose(q).p - P.p).norm() > 1e-4);
  // every convention's engine Model reproduces its poses at its "tool" frame
  for (const DhRobot* r : std::initializer_list<const DhRobot*>{&std_robot, &mod_robot, &hayati}) {
    const Model model = r->to_model();
    Data data(model);
    forward_kinematics(model, data, q);
    update_frame_placements(model, data);
    const SE3 F = data.oMf[model.frame_id("tool")];
    const SE3 Pr = r->pose(q);
    CHECK((F.p - Pr.p).norm() < 1e-13);
    CHECK((F.R - Pr.R).norm() < 1e-13);
  }
  CHECK(std_robot.parameter_names()[5 * 2 + 1] == "d[3]");
  CHECK(std_robot.parameter_names()[30] == "base.x");
  CHECK(std_robot.parameter_names()[41] == "tool.rz");
  CHECK((std_robot.with_parameters(std_robot.parameters()).pose(q).p - P.p).norm() < 1e-14);
}

TEST_CASE("the identification Jacobian equals central differences", "[calibration]") {
  std::mt19937 rng(2);
  for (DhConvention c : {DhConvention::Standard, DhConvention::Modified}) {
    DhRobot r = random_robot(rng, c);
    for (auto& row : r.rows) row.beta = 0.05;
    const Eigen::VectorXd q = random_samples(1, 6, rng).row(0).transpose();
    const Eigen::MatrixXd J = identification_jacobian(r, q, true);
    REQUIRE(J.rows() == 6);
    REQUIRE(J.cols() == r.nparams());
    const Eigen::VectorXd p = r.parameters();
    const SE3 T0 = r.pose(q);
    const double h = 1e-6;
    for (int k = 0; k < r.nparams(); ++k) {
      Eigen::VectorXd pp = p, pm = p;
      pp[k] += h;
      pm[k] -= h;
      const SE3 Tp = r.with_parameters(pp).pose(q), Tm = r.with_parameters(pm).pose(q);
      Eigen::Matrix<double, 6, 1> col;
      col << (Tp.p - Tm.p) / (2 * h), (so3_log<double>(T0.R.transpose() * Tp.R) - so3_log<double>(T0.R.transpose() * Tm.R)) / (2 * h);
      INFO("parameter " << r.parameter_names()[k]);
      CHECK((J.col(k) - col).norm() < 1e-7);
    }
  }
}

TEST_CASE("noise-free positions: residual below 1e-9 m, the unidentifiable combinations named", "[calibration]") {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 3; ++trial) {
    const DhRobot nominal = random_robot(rng);
    const DhRobot actual = perturbed(nominal, 2e-3, rng);
    const Eigen::MatrixXd Q = random_samples(40, 6, rng);
    const CalibrationResult res = calibrate(nominal, Q, positions_of(actual, Q));
    const double rms_before = res.iterations.front().rms_position, after = res.iterations.back().max_position;
    INFO("trial " << trial << ": rms " << rms_before << " -> max " << after << " m in " << res.iterations.size() - 1
                  << " iterations; rank " << res.identifiability.rank << " of " << res.parameter_names.size());
    CHECK(res.converged);
    CHECK(rms_before > 1e-3);
    CHECK(after < 1e-9);
    // the data (positions only) cannot see every default parameter: named, not silently fitted
    CHECK(res.identifiability.rank < static_cast<int>(res.parameter_names.size()));
    CHECK(!res.identifiability.unidentifiable.empty());
    // what it can see is recovered: new poses are predicted to the same accuracy
    CHECK(max_position_difference(res.robot, actual, random_samples(50, 6, rng)) < 1e-8);
  }
}

TEST_CASE("parallel axes: d offsets without beta are unidentifiable, with beta the tilt is found", "[calibration]") {
  // joints 2 and 3 parallel (alpha_2 = 0): the common normal slides along them
  std::vector<DhRow> rows{{0, 0.3, 0.05, M_PI / 2, 0}, {0, 0, 0.4, 0, 0}, {0, 0, 0.35, M_PI / 2, 0},
                          {0, 0.3, 0, -M_PI / 2, 0}, {0, 0, 0, M_PI / 2, 0}, {0, 0.1, 0, 0, 0}};
  const DhRobot nominal(rows, DhConvention::Standard);
  std::mt19937 rng(4);
  const Eigen::MatrixXd Q = random_samples(60, 6, rng);
  CalibrationOptions o;
  o.parameters = std::vector<std::string>{"d[2]", "d[3]", "a[2]", "a[3]"};
  const CalibrationResult res = calibrate(nominal, Q, positions_of(nominal, Q), o);
  const auto& un = res.identifiability.unidentifiable;
  INFO("rank " << res.identifiability.rank << ", unidentifiable: " << un.size());
  CHECK(res.identifiability.rank == 3);
  CHECK(std::find(un.begin(), un.end(), "d[2]") != un.end());
  CHECK(std::find(un.begin(), un.end(), "d[3]") != un.end());
  CHECK(std::find(un.begin(), un.end(), "a[2]") == un.end());
  // Hayati's beta on the parallel pair: a small tilt of joint 3's axis is recovered
  DhRobot actual = nominal;
  actual.rows[1].beta = 2e-3;
  o.parameters = std::vector<std::string>{"beta[2]", "a[2]", "a[3]", "theta_offset[2]"};
  const CalibrationResult tilt = calibrate(nominal, Q, positions_of(actual, Q), o);
  CHECK(tilt.identifiability.unidentifiable.empty());
  CHECK(tilt.robot.rows[1].beta == Approx(2e-3).epsilon(1e-8));
}

TEST_CASE("with noise the errors follow the reported covariance (Monte Carlo)", "[calibration]") {
  std::mt19937 rng(5);
  const DhRobot nominal = random_robot(rng);
  const DhRobot actual = perturbed(nominal, 1e-3, rng);
  const Eigen::MatrixXd Q = random_samples(30, 6, rng);
  const Eigen::MatrixXd clean = positions_of(actual, Q);
  CalibrationOptions o;  // a fully identifiable set from positions: lengths and twists
  o.parameters = std::vector<std::string>{};
  for (int i = 1; i <= 6; ++i)
    for (const char* w : {"a", "alpha"}) o.parameters->push_back(std::string(w) + "[" + std::to_string(i) + "]");
  for (int i = 2; i <= 6; ++i) o.parameters->push_back("d[" + std::to_string(i) + "]");
  const int L = static_cast<int>(o.parameters->size());
  const std::vector<std::string> names = nominal.parameter_names();
  Eigen::VectorXd truth(L);
  for (int c = 0; c < L; ++c)
    truth[c] = actual.parameters()[std::find(names.begin(), names.end(), (*o.parameters)[c]) - names.begin()];
  std::normal_distribution<double> noise(0.0, 1e-5);
  const int runs = 60;
  double mean_chi2 = 0;
  for (int run = 0; run < runs; ++run) {
    Eigen::MatrixXd y = clean;
    for (Eigen::Index k = 0; k < y.size(); ++k) y(k) += noise(rng);
    // only these parameters differ from the truth: start from the truth but for them
    Eigen::VectorXd start = actual.parameters();
    for (int c = 0; c < L; ++c) start[std::find(names.begin(), names.end(), (*o.parameters)[c]) - names.begin()] =
        nominal.parameters()[std::find(names.begin(), names.end(), (*o.parameters)[c]) - names.begin()];
    const CalibrationResult res = calibrate(actual.with_parameters(start), Q, y, o);
    REQUIRE(res.identifiability.rank == L);
    Eigen::VectorXd est(L);
    for (int c = 0; c < L; ++c)
      est[c] = res.robot.parameters()[std::find(names.begin(), names.end(), (*o.parameters)[c]) - names.begin()];
    const Eigen::VectorXd e = est - truth;
    mean_chi2 += e.dot(res.covariance.ldlt().solve(e)) / runs;
  }
  INFO("mean Mahalanobis^2 " << mean_chi2 << " for " << L << " parameters (expected " << L << ")");
  CHECK(mean_chi2 > 0.7 * L);
  CHECK(mean_chi2 < 1.3 * L);
}

TEST_CASE("robust losses: Cauchy and Huber discount outliers that spoil least squares", "[calibration]") {
  std::mt19937 rng(6);
  const DhRobot nominal = random_robot(rng);
  const DhRobot actual = perturbed(nominal, 1e-3, rng);
  const Eigen::MatrixXd Q = random_samples(60, 6, rng);
  Eigen::MatrixXd y = positions_of(actual, Q);
  for (int k = 0; k < 60; k += 10) y(k, 2) += 5e-3;  // one sample in ten 5 mm off
  const Eigen::MatrixXd test = random_samples(40, 6, rng);
  double error[3];
  int i = 0;
  for (RobustLoss loss : {RobustLoss::Squared, RobustLoss::Huber, RobustLoss::Cauchy}) {
    CalibrationOptions o;
    o.loss = loss;
    o.loss_scale = 1e-4;
    error[i++] = max_position_difference(calibrate(nominal, Q, y, o).robot, actual, test);
  }
  INFO("held-out error: squared " << error[0] << ", Huber " << error[1] << ", Cauchy " << error[2] << " m");
  CHECK(error[1] < 0.5 * error[0]);
  CHECK(error[2] < 0.05 * error[0]);
}

TEST_CASE("pose selection: the chosen poses are better conditioned than random ones", "[calibration]") {
  std::mt19937 rng(8);
  const DhRobot nominal = random_robot(rng);
  const Eigen::MatrixXd candidates = random_samples(200, 6, rng);
  const int K = 12;
  const std::vector<int> chosen = select_poses(nominal, candidates, K);
  REQUIRE(static_cast<int>(chosen.size()) == K);
  // the default parameters: theta_offset, d, a, alpha of each row and the tool position
  std::vector<int> cols;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 4; ++k) cols.push_back(5 * i + k);
  for (int k = 0; k < 3; ++k) cols.push_back(36 + k);
  auto log_det = [&](const std::vector<int>& rows) {  // of J^T J, columns scaled over all candidates
    Eigen::MatrixXd all(3 * candidates.rows(), static_cast<int>(cols.size()));
    for (Eigen::Index k = 0; k < candidates.rows(); ++k)
      all.middleRows<3>(3 * k) = identification_jacobian(nominal, candidates.row(k).transpose())(Eigen::all, cols);
    const Eigen::VectorXd scale = all.colwise().norm().transpose();
    Eigen::MatrixXd J(3 * rows.size(), static_cast<int>(cols.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) J.middleRows<3>(3 * r) = all.middleRows<3>(3 * rows[r]);
    J = J * scale.cwiseInverse().asDiagonal();
    const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
    double sum = 0;
    for (int i = 0; i < 23; ++i) sum += std::log(s[i]);  // the identifiable rank of this set (see above)
    return sum;
  };
  const double best = log_det(chosen);
  int beaten = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<int> rows(200);
    std::iota(rows.begin(), rows.end(), 0);
    std::shuffle(rows.begin(), rows.end(), rng);
    rows.resize(K);
    if (log_det(rows) >= best) ++beaten;
  }
  INFO("greedy log det " << best << "; random sets beating it: " << beaten << " of 20");
  CHECK(beaten == 0);
  CHECK_THROWS_WITH(select_poses(nominal, candidates, 0), Catch::Contains("K = 0"));
}

TEST_CASE("calibration: bad input raises named errors", "[calibration][errors]") {
  std::mt19937 rng(7);
  const DhRobot nominal = random_robot(rng);
  const Eigen::MatrixXd Q = random_samples(4, 6, rng);
  const Eigen::MatrixXd y = positions_of(nominal, Q);
  CHECK_THROWS_WITH(calibrate(nominal, Q, y), Catch::Contains("too few poses"));
  const Eigen::MatrixXd Q20 = random_samples(20, 6, rng);
  Eigen::MatrixXd y20 = positions_of(nominal, Q20);
  y20(3, 1) = std::nan("");
  CHECK_THROWS_WITH(calibrate(nominal, Q20, y20), Catch::Contains("measurement 3"));
  CHECK_THROWS_WITH(calibrate(nominal, Q20.leftCols(5), positions_of(nominal, Q20)), Catch::Contains("columns"));
  CalibrationOptions o;
  o.parameters = std::vector<std::string>{};
  CHECK_THROWS_WITH(calibrate(nominal, Q20, positions_of(nominal, Q20), o), Catch::Contains("nothing to identify"));
  o.parameters = std::vector<std::string>{"d[9]"};
  CHECK_THROWS_WITH(calibrate(nominal, Q20, positions_of(nominal, Q20), o), Catch::Contains("unknown parameter 'd[9]'"));
  CHECK_THROWS_WITH(DhRobot({}, DhConvention::Standard), Catch::Contains("no rows"));
  CHECK_THROWS_WITH(DhRobot({{0, std::nan(""), 0, 0, 0}}, DhConvention::Standard), Catch::Contains("d[1]"));
}
