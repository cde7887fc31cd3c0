// Compliance-aware calibration (issue 18): fixed DH rows against the folded table, the linear-spring
// deflection against the engine's exact static deflection and a closed form, its Jacobian against
// central differences of the exact one, noise-free recovery of geometry and stiffness with the
// unloaded joints named, and bad input.
#include <catch2/catch.hpp>

#include <random>

#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/calibration/calibrate.hpp"
#include "flexdyn/calibration/dh_compliance.hpp"

using namespace flexdyn;

namespace {

constexpr double mm = 1e-3;

/// The seed's Meca500 (Table 4.1), 7 rows with row 4 fixed, in m.
DhRobot meca500_nominal() {
  const double h = M_PI / 2;
  std::vector<DhRow> rows = {{-h, 135 * mm, 0, -h}, {0, 0, 135 * mm, 0}, {0, 0, 38 * mm, -h}, {0, 120 * mm, 0, 0},
                             {0, 0, 0, h},           {0, 0, 0, -h},       {M_PI, 70 * mm, 0, 0}};
  rows[3].fixed = true;
  return DhRobot(rows, DhConvention::Standard);
}

/// The seed's actual robot (Table 4.2).
DhRobot meca500_actual() {
  std::vector<DhRow> rows = {{-1.5708, 137 * mm, 0, -1.5708},     {-0.1, 0, 136.4 * mm, -0.06},
                             {-0.15, 0, 40.3 * mm, -1.5668},      {0.06, 120.35 * mm, 0, -0.004},
                             {-0.15, 0.16 * mm, 0, 1.5708},       {0, -0.027 * mm, 0, -1.5708},
                             {3.1416, 70 * mm, 0, 0}};
  rows[3].fixed = true;
  return DhRobot(rows, DhConvention::Standard);
}

/// Link masses along the arm (kg, centres of mass in each row's frame) and a 0.5 kg payload.
DhCompliance meca500_compliance(double axial, double tilt) {
  const double m[7] = {1.0, 0.8, 0.6, 0.4, 0.3, 0.2, 0.05};
  const Eigen::Vector3d c[7] = {{0, 0, 0.03}, {-0.0675, 0, 0}, {-0.019, 0, 0}, {0, 0, -0.06},
                                {0, 0.01, 0}, {0, 0, 0.005},   {0, 0, -0.01}};
  std::vector<Inertia> bodies;
  for (int i = 0; i < 7; ++i) bodies.emplace_back(m[i], c[i], 0.4 * m[i] * 0.03 * 0.03 * Eigen::Matrix3d::Identity());
  DhCompliance d(bodies, 6, axial, tilt);
  d.payload = Inertia(0.5, Eigen::Vector3d(0, 0, 0.03), 1e-5 * Eigen::Matrix3d::Identity());
  return d;
}

Eigen::MatrixXd meca500_samples(int K, std::mt19937& rng) {  // the seed's Table 4.5 ranges, q6 = 0
  const double lo[6] = {-175, -60, -120, -160, -90, 0}, hi[6] = {175, 60, 60, 160, 90, 0};
  std::uniform_real_distribution<double> U(0, 1);
  Eigen::MatrixXd Q(K, 6);
  for (int k = 0; k < K; ++k)
    for (int j = 0; j < 6; ++j) Q(k, j) = (lo[j] + (hi[j] - lo[j]) * U(rng)) * M_PI / 180;
  return Q;
}

SE3 linear_pose(const DhRobot& r, const DhCompliance& c, const Eigen::VectorXd& q, int passes = 3) {
  Eigen::VectorXd cc(2 * r.njoints());
  cc << c.axial_stiffness.cwiseInverse(), c.tilt_stiffness.cwiseInverse();
  return dh_deflected_pose<double>(r, c, r.parameters(), cc, q, passes);
}

}  // namespace

TEST_CASE("a fixed DH row equals the table with that row folded into the next", "[calibration][compliance]") {
  // the seed's row 4 (0, 120, 0, 0) without a joint, then row 5 (q4, 0, 0, pi/2): Tz commutes with Rz,
  // so the pair is the 6-row table's (q4, 120, 0, pi/2)
  const DhRobot seven = meca500_nominal();
  std::vector<DhRow> rows6 = seven.rows;
  rows6[4].d = 120 * mm;
  rows6.erase(rows6.begin() + 3);
  const DhRobot six(rows6, DhConvention::Standard);
  REQUIRE(seven.nrows() == 7);
  REQUIRE(seven.njoints() == 6);
  REQUIRE(seven.nparams() == 7 * 5 + 12);
  std::mt19937 rng(3);
  const Eigen::MatrixXd Q = meca500_samples(20, rng);
  const DhCompliance comp = meca500_compliance(2000, 1e4);
  const Model model = seven.to_model(comp.inertias);
  Data data(model);
  for (int k = 0; k < Q.rows(); ++k) {
    const Eigen::VectorXd q = Q.row(k).transpose();
    CHECK((seven.pose(q).p - six.pose(q).p).norm() < 1e-14);
    CHECK((seven.pose(q).R - six.pose(q).R).norm() < 1e-13);
    forward_kinematics(model, data, q);
    const SE3& T = update_frame_placement(model, data, model.frame_id("tool"));
    CHECK((T.p - seven.pose(q).p).norm() < 1e-14);
  }
  // the seed's q = 0 puts the flange at (0, -173, -55) mm (135 + 38 below the shoulder, 120 + 70 ... )
  const Eigen::Vector3d p0 = seven.pose(Eigen::VectorXd::Zero(6)).p / mm;
  CHECK((p0 - Eigen::Vector3d(0, -173, -55)).norm() < 1e-9);
  CHECK_THROWS_WITH(DhRobot(std::vector<DhRow>{{0, 0.1, 0, 0, 0, true}}, DhConvention::Standard),
                    Catch::Contains("no joint"));
}

TEST_CASE("the linear-spring deflection against the engine's static deflection and a closed form",
          "[calibration][compliance]") {
  // one horizontal link of mass m at l on a joint whose axis is horizontal: delta = m g l / k
  {
    const DhRobot arm(std::vector<DhRow>{{0, 0, 0.4, 0}}, DhConvention::Standard,
                      SE3(detail::rotation_about<double>(0, M_PI / 2).R, Eigen::Vector3d::Zero()));
    DhCompliance c(std::vector<Inertia>{Inertia(2.0, Eigen::Vector3d(-0.2, 0, 0), 1e-3 * Eigen::Matrix3d::Identity())}, 1,
                   500.0, 1e5);
    const double delta = 2.0 * 9.81 * 0.2 / 500.0;
    const SE3 exact = deflected_pose(arm, c, Eigen::VectorXd::Zero(1));
    const SE3 linear = linear_pose(arm, c, Eigen::VectorXd::Zero(1), 1);
    // the tip drops by about l delta (exact: k theta = m g l_c cos(theta))
    CHECK(-exact.p.z() == Approx(0.4 * delta).epsilon(2e-2));
    CHECK(-linear.p.z() == Approx(0.4 * std::sin(delta)).epsilon(1e-9));
  }
  // the Meca500 under gravity: the sag is ~1 mm; the linear model is within 1e-3 of it, and (with
  // bearings rigid in translation, which it neglects) the difference falls like 1/k^2 while the sag
  // falls like 1/k
  const DhRobot r = meca500_actual();
  std::mt19937 rng(5);
  const Eigen::MatrixXd Q = meca500_samples(8, rng);
  double previous_gap = 0, previous_sag = 0;
  for (double k : {2000.0, 20000.0}) {
    DhCompliance c = meca500_compliance(k, 5 * k);
    c.translational_stiffness = 1e13;
    double gap = 0, sag = 0;
    for (int s = 0; s < Q.rows(); ++s) {
      const Eigen::VectorXd q = Q.row(s).transpose();
      const SE3 exact = deflected_pose(r, c, q);
      sag = std::max(sag, (exact.p - r.pose(q).p).norm());
      gap = std::max(gap, (exact.p - linear_pose(r, c, q).p).norm());
    }
    INFO("k = " << k << ": sag " << sag << " m, linear model off by " << gap << " m");
    CHECK(gap < 1e-3 * sag);
    if (previous_gap > 0) {
      CHECK(previous_sag / sag == Approx(10).epsilon(0.05));
      CHECK(previous_gap / gap > 30);
    }
    previous_gap = gap;
    previous_sag = sag;
    if (k == 2000.0) CHECK(sag > 0.3e-3);
  }
}

TEST_CASE("the compliance Jacobian equals central differences of the exact deflection", "[calibration][compliance]") {
  const DhRobot r = meca500_actual();
  const DhCompliance c = meca500_compliance(2000, 1e4);
  const Eigen::VectorXd q = (Eigen::VectorXd(6) << 0.2, 0.9, -0.3, 0.2, 0.5, 0).finished();
  const Eigen::MatrixXd J = identification_jacobian(r, c, q, true);
  REQUIRE(J.rows() == 6);
  REQUIRE(J.cols() == r.nparams() + 12);
  const SE3 T0 = deflected_pose(r, c, q);
  auto pose_at = [&](const DhRobot& rr, const DhCompliance& cc) {
    const SE3 T = deflected_pose(rr, cc, q);
    Eigen::Matrix<double, 6, 1> y;
    y << T.p, so3_log<double>(Eigen::Matrix3d(T0.R.transpose() * T.R));
    return y;
  };
  const Eigen::VectorXd p = r.parameters();
  for (int col = 0; col < J.cols(); ++col) {
    Eigen::Matrix<double, 6, 1> fd;
    if (col < r.nparams()) {
      const double h = 1e-6;
      Eigen::VectorXd pp = p, pm = p;
      pp[col] += h;
      pm[col] -= h;
      fd = (pose_at(r.with_parameters(pp), c) - pose_at(r.with_parameters(pm), c)) / (2 * h);
    } else {
      const int j = (col - r.nparams()) % 6;
      const bool axial = col - r.nparams() < 6;
      const double k = axial ? c.axial_stiffness[j] : c.tilt_stiffness[j], h = 1e-4 * k;
      DhCompliance cp = c, cm = c;
      (axial ? cp.axial_stiffness : cp.tilt_stiffness)[j] += h;
      (axial ? cm.axial_stiffness : cm.tilt_stiffness)[j] -= h;
      fd = (pose_at(r, cp) - pose_at(r, cm)) / (2 * h);
    }
    INFO("column " << col << ": autodiff " << J.col(col).transpose() << ", differences " << fd.transpose());
    // the Jacobian is the linear-spring model's: O(delta) = 1e-2 from the exact one
    CHECK((J.col(col) - fd).norm() <= 2e-2 * fd.norm() + 1e-11);
  }
}

TEST_CASE("compliance-aware calibration recovers geometry and stiffness and names the unloaded joints",
          "[calibration][compliance]") {
  const DhRobot nominal = meca500_nominal(), actual = meca500_actual();
  const DhCompliance truth = meca500_compliance(2000, 1e4);
  std::mt19937 rng(7);
  const Eigen::MatrixXd Q = meca500_samples(60, rng), Qt = meca500_samples(20, rng);
  std::vector<SE3> Y, Yt;
  for (int k = 0; k < Q.rows(); ++k) Y.push_back(deflected_pose(actual, truth, Q.row(k).transpose()));
  for (int k = 0; k < Qt.rows(); ++k) Yt.push_back(deflected_pose(actual, truth, Qt.row(k).transpose()));
  const CalibrationResult geo = calibrate(nominal, Q, Y, CalibrationOptions());
  // the held-out worst position error of a calibrated robot
  auto held_out = [&](const CalibrationResult& r) {
    double worst = 0;
    for (int k = 0; k < Qt.rows(); ++k) {
      const Eigen::VectorXd q = Qt.row(k).transpose();
      const SE3 T = r.compliance ? deflected_pose(r.robot, *r.compliance, q) : r.robot.pose(q);
      worst = std::max(worst, (T.p - Yt[k].p).norm());
    }
    return worst;
  };
  const double worst_geometric = held_out(geo);
  CHECK(worst_geometric > 1e-4);  // gravity sag the geometry cannot absorb
  {  // the loaded springs identified, the wrist's known: the geometry and stiffness exactly
    CalibrationOptions o;
    o.compliance = truth;  // the wrist's springs as they are; the loaded ones guessed 25 % stiff and soft
    o.compliance->axial_stiffness[1] = 2500;
    o.compliance->axial_stiffness[2] = 1500;
    o.compliance->tilt_stiffness[0] = 1.25e4;
    o.identify_rigid_null = true;  // noise-free: fit what only gravity reveals too
    std::vector<std::string> names;
    for (int i = 1; i <= 7; ++i)
      for (const char* w : {"theta_offset", "d", "a", "alpha"}) names.push_back(std::string(w) + "[" + std::to_string(i) + "]");
    for (const char* w : {"tool.x", "tool.y", "tool.z", "k_axis[2]", "k_axis[3]", "k_tilt[1]"}) names.push_back(w);
    o.parameters = names;
    const CalibrationResult res = calibrate(nominal, Q, Y, o);
    INFO(res.message << "; held-out worst: geometric " << worst_geometric << " m, compliance-aware " << held_out(res));
    CHECK(res.converged);
    CHECK(held_out(res) < 1e-6);
    CHECK(res.compliance->axial_stiffness[1] == Approx(2000).epsilon(1e-3));
    CHECK(res.compliance->axial_stiffness[2] == Approx(2000).epsilon(1e-3));
    CHECK(res.compliance->tilt_stiffness[0] == Approx(1e4).epsilon(1e-3));
    // estimates and standard errors in N m/rad, in parameter_names order
    const auto at = std::find(res.parameter_names.begin(), res.parameter_names.end(), "k_axis[2]") - res.parameter_names.begin();
    CHECK(res.estimates[at] == Approx(res.compliance->axial_stiffness[1]));
    CHECK(res.standard_errors[at] >= 0);
  }
  {  // every spring from one guess (linear springs, the fast stage): the sag removed, the unloaded named
    // (by default the geometric combinations the rigid robot cannot see stay unidentifiable, so
    // the fit stops a few micrometres from the truth)
    CalibrationOptions o;
    o.compliance = meca500_compliance(1500, 8000);
    o.deflection = CalibrationOptions::Deflection::Linear;
    const CalibrationResult res = calibrate(nominal, Q, Y, o);
    INFO(res.message << "; held-out worst: geometric " << worst_geometric << " m, compliance-aware " << held_out(res));
    CHECK(res.converged);
    CHECK(held_out(res) < 0.03 * worst_geometric);
    CHECK(res.compliance->axial_stiffness[1] == Approx(2000).epsilon(0.05));
    CHECK(res.compliance->axial_stiffness[2] == Approx(2000).epsilon(0.05));
    // joint 1 is vertical: gravity never twists it, so its axial stiffness is named and left at the guess
    const auto& un = res.identifiability.unidentifiable;
    CHECK(std::find(un.begin(), un.end(), "k_axis[1]") != un.end());
    CHECK(std::find(un.begin(), un.end(), "k_axis[2]") == un.end());
    CHECK(res.compliance->axial_stiffness[0] == 1500);
  }
}

TEST_CASE("compliance-aware calibration: bad input raises named errors", "[calibration][compliance][errors]") {
  const DhRobot nominal = meca500_nominal();
  std::mt19937 rng(9);
  const Eigen::MatrixXd Q = meca500_samples(30, rng);
  const Eigen::MatrixXd P = Eigen::MatrixXd::Zero(30, 3);
  CalibrationOptions o;
  o.parameters = std::vector<std::string>{"k_axis[2]"};
  CHECK_THROWS_WITH(calibrate(nominal, Q, P, o), Catch::Contains("k_axis[2]") && Catch::Contains("compliance"));
  o.compliance = meca500_compliance(2000, 1e4);
  o.compliance->axial_stiffness[2] = -1;
  CHECK_THROWS_WITH(calibrate(nominal, Q, P, o), Catch::Contains("axial stiffness of joint 3"));
  o.compliance = meca500_compliance(2000, 1e4);
  o.compliance->tilt_stiffness.resize(5);
  CHECK_THROWS_WITH(calibrate(nominal, Q, P, o), Catch::Contains("tilt_stiffness has 5 entries, the robot 6 joints"));
  o.compliance = meca500_compliance(2000, 1e4);
  o.compliance->inertias.pop_back();
  CHECK_THROWS_WITH(calibrate(nominal, Q, P, o), Catch::Contains("one inertia per row (7)"));
  o.compliance = meca500_compliance(2000, 1e4);
  o.parameters = std::vector<std::string>{"k_axis[7]"};
  CHECK_THROWS_WITH(calibrate(nominal, Q, P, o), Catch::Contains("unknown parameter 'k_axis[7]'"));
  CHECK_THROWS_WITH(deflected_pose(nominal, meca500_compliance(2000, 1e4), Eigen::VectorXd::Zero(7)),
                    Catch::Contains("q has size 7"));
}
