// Kinematic calibration by Levenberg-Marquardt on the identifiable subspace (calibration/calibrate.hpp;
// SPEC §5, seed eqs 2.6-2.10), rigid or compliance-aware; the measurement model is in
// identification_model.hpp.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "identification_model.hpp"
#include "flexdyn/exception.hpp"

namespace flexdyn {

using namespace calibration_detail;

namespace {

double robust_weight(RobustLoss loss, double e, double c) {
  switch (loss) {
    case RobustLoss::Squared: return 1;
    case RobustLoss::Huber: return e <= c ? 1 : c / e;
    case RobustLoss::Cauchy: return 1 / (1 + (e / c) * (e / c));
  }
  return 1;
}

double robust_cost(RobustLoss loss, double e, double c) {  // rho(e), rho ~ e^2 / 2 near 0
  switch (loss) {
    case RobustLoss::Squared: return 0.5 * e * e;
    case RobustLoss::Huber: return e <= c ? 0.5 * e * e : c * (e - 0.5 * c);
    case RobustLoss::Cauchy: return 0.5 * c * c * std::log1p((e / c) * (e / c));
  }
  return 0.5 * e * e;
}

/// Levenberg-Marquardt from pr's robot and compliance; `exact`: the residuals of the engine's static
/// deflection (else of the linear-spring model the Jacobian is taken from); `frozen`: entries of P
/// held at their start (their columns treated as unseen, so they are reported unidentifiable).
CalibrationResult solve(const Problem& pr, const std::vector<Sample>& samples, const CalibrationOptions& o, bool exact,
                        const std::vector<int>& frozen = {}) {
  const double rank_tolerance = o.rank_tolerance.value_or(pr.compliance ? 1e-5 : 1e-8);
  if (!(o.loss_scale > 0) || !(o.orientation_weight > 0) || o.max_iterations < 1 || !(rank_tolerance > 0))
    throw ArgumentError(std::string(kFn) + ": loss_scale, orientation_weight and rank_tolerance must be > 0 and "
                        "max_iterations >= 1");
  if (pr.compliance) pr.compliance->check(pr.robot, kFn);
  const std::vector<int> sel = selection(pr, o);
  const int L = static_cast<int>(sel.size());
  int m = 0;
  for (const Sample& s : samples) m += rows_per(s);
  if (m < L)
    throw ArgumentError(std::string(kFn) + ": " + std::to_string(samples.size()) + " poses give " + std::to_string(m) +
                        " equations for " + std::to_string(L) + " parameters: too few poses");
  const std::vector<std::string> all_names = pr.names();
  const int K = static_cast<int>(samples.size());
  const int np = pr.np();

  Eigen::VectorXd p = pr.start(), g(m), y(m), wrow(m);
  Eigen::MatrixXd J(m, L);
  std::vector<double> sample_weight(static_cast<std::size_t>(K), 1.0);
  {
    int row = 0;
    for (const Sample& s : samples) {
      y.segment<3>(row) = s.position;
      if (s.has_orientation) y.segment<3>(row + 3).setZero();
      row += rows_per(s);
    }
  }
  // the residuals r = y - g(P) and the robust cost at P
  auto residuals = [&](const Eigen::VectorXd& pp, Eigen::VectorXd& r, double& cost) {
    if (pr.compliance && exact) {
      exact_predictions(pr, pp, samples, o.orientation_weight, g);
    } else {
      int row = 0;
      Eigen::MatrixXd none(6, 1);
      for (const Sample& s : samples) {
        evaluate(pr, pp, s, o.orientation_weight, {}, g.segment(row, rows_per(s)), none.topRows(rows_per(s)));
        row += rows_per(s);
      }
    }
    r = y - g;
    cost = 0;
    int row = 0;
    for (const Sample& s : samples) {
      cost += robust_cost(o.loss, r.segment(row, rows_per(s)).norm(), o.loss_scale);
      row += rows_per(s);
    }
  };
  // the Jacobian's chosen columns at P
  auto jacobian = [&](const Eigen::VectorXd& pp) {
    int row = 0;
    Eigen::VectorXd gk(6);
    Eigen::MatrixXd Jk(6, std::max(L, 1));
    for (const Sample& s : samples) {
      const int mk = rows_per(s);
      evaluate(pr, pp, s, o.orientation_weight, sel, gk.head(mk), Jk.topRows(mk));
      J.middleRows(row, mk) = Jk.topRows(mk).leftCols(L);
      row += mk;
    }
  };

  CalibrationResult res;
  for (int k : sel) res.parameter_names.push_back(all_names[static_cast<std::size_t>(k)]);
  Eigen::VectorXd r;
  double cost = 0;
  residuals(p, r, cost);
  jacobian(p);
  double lambda = -1, nu = 2;
  Eigen::VectorXd D(L);
  Eigen::BDCSVD<Eigen::MatrixXd> svd;  // divide and conquer: tall matrices of thousands of rows
  int rank = 0;
  auto record = [&](int it, double lam) {
    CalibrationIteration step;
    step.iteration = it;
    step.cost = cost;
    step.lambda = lam;
    step.parameters = p.head(np);
    if (pr.compliance) step.stiffness = p.tail(pr.nc()).cwiseInverse();
    double sum = 0, worst = 0;
    int row = 0;
    for (const Sample& s : samples) {
      const double e = r.segment<3>(row).norm();
      sum += e * e;
      worst = std::max(worst, e);
      row += rows_per(s);
    }
    step.rms_position = std::sqrt(sum / K);
    step.max_position = worst;
    res.iterations.push_back(step);
  };
  // the weighted, column-scaled Jacobian and its SVD at the current point
  // compliance-aware: the combinations the rigid robot cannot see (two offsets about one axis, the
  // tool's roll about a joint that never turns) stay unidentifiable. The gravity moments make them
  // visible by 1e-7 or less: numerically, not statistically, and Gauss-Newton steps along them are
  // too long to converge. Their basis in parameter units (L x z), from the rigid Jacobian at the start.
  Eigen::MatrixXd rigid_null = Eigen::MatrixXd::Zero(L, 0);
  auto rigid_null_space = [&] {
    if (!pr.compliance || o.identify_rigid_null) return;
    const Problem rigid{pr.robot, nullptr};
    std::vector<int> geo, at;
    for (int c = 0; c < L; ++c)
      if (sel[static_cast<std::size_t>(c)] < np) {
        geo.push_back(sel[static_cast<std::size_t>(c)]);
        at.push_back(c);
      }
    const int G = static_cast<int>(geo.size());
    if (G > 0) {
      Eigen::MatrixXd Jr(m, G), Jk(6, G);
      Eigen::VectorXd gk(6), ph = p.head(np);
      int row = 0;
      for (const Sample& smp : samples) {
        const int mk = rows_per(smp);
        evaluate(rigid, ph, smp, o.orientation_weight, geo, gk.head(mk), Jk.topRows(mk));
        Jr.middleRows(row, mk) = Jk.topRows(mk);
        row += mk;
      }
      Eigen::VectorXd Dr(G);
      for (int c = 0; c < G; ++c) Dr[c] = Jr.col(c).norm() > 0 ? Jr.col(c).norm() : 1.0;
      const Eigen::BDCSVD<Eigen::MatrixXd> rsvd(Jr * Dr.cwiseInverse().asDiagonal(), Eigen::ComputeThinV);
      const Eigen::VectorXd& rs = rsvd.singularValues();
      int rr = 0;
      while (rr < rs.size() && rs[rr] > 1e-8 * rs[0]) ++rr;
      rigid_null = Eigen::MatrixXd::Zero(L, G - rr);
      for (int i = 0; i < G; ++i) rigid_null.row(at[static_cast<std::size_t>(i)]) = rsvd.matrixV().row(i).tail(G - rr) / Dr[i];
    }
  };
  auto factor = [&] {
    rigid_null_space();
    int row = 0;
    for (int k = 0; k < K; ++k) {
      const int mk = rows_per(samples[static_cast<std::size_t>(k)]);
      const double e = r.segment(row, mk).norm();
      sample_weight[static_cast<std::size_t>(k)] = robust_weight(o.loss, e, o.loss_scale);
      wrow.segment(row, mk).setConstant(std::sqrt(sample_weight[static_cast<std::size_t>(k)]));
      row += mk;
    }
    Eigen::MatrixXd Jw = wrow.asDiagonal() * J;
    // a column the data cannot see (the stiffness about a vertical joint 1, which gravity never
    // loads) must not be scaled up into a unit column of rounding: columns are compared in metres
    // per unit change of a parameter (1 m, 1 rad, or a compliance by its own value); below 1e-10
    // of the largest, a column is rounding
    Eigen::VectorXd seen(L);
    for (int c = 0; c < L; ++c) {
      const int k = sel[static_cast<std::size_t>(c)];
      seen[c] = Jw.col(c).norm() * (k >= np ? std::abs(p[k]) : 1.0);
    }
    for (int c = 0; c < L; ++c) {
      const bool held = std::find(frozen.begin(), frozen.end(), sel[static_cast<std::size_t>(c)]) != frozen.end();
      if (held || !(seen[c] > 1e-10 * seen.maxCoeff())) Jw.col(c).setZero();
      const double nrm = Jw.col(c).norm();
      D[c] = nrm > 0 ? nrm : 1.0;
    }
    Eigen::MatrixXd Js = Jw * D.cwiseInverse().asDiagonal();
    if (rigid_null.cols() > 0) {  // project the rigid robot's null combinations out (scaled coordinates)
      const Eigen::MatrixXd N = Eigen::HouseholderQR<Eigen::MatrixXd>(D.asDiagonal() * rigid_null).householderQ() *
                                Eigen::MatrixXd::Identity(L, rigid_null.cols());
      Js -= (Js * N) * N.transpose();
    }
    svd.compute(Js, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    rank = 0;
    while (rank < s.size() && s[rank] > rank_tolerance * s[0]) ++rank;
  };
  record(0, 0);
  factor();
  res.converged = false;
  res.message = "the iteration limit was reached";
  for (int it = 1; it <= o.max_iterations; ++it) {
    const Eigen::VectorXd& s = svd.singularValues();
    if (lambda < 0) lambda = 1e-6 * s[0] * s[0];
    // (nu: Nielsen's growth factor, reset after every accepted step)
    const Eigen::VectorXd rw = wrow.cwiseProduct(r);
    const Eigen::VectorXd Utr = svd.matrixU().leftCols(rank).transpose() * rw;
    bool accepted = false;
    Eigen::VectorXd step_s, p_new, r_new;
    double cost_new = 0, gain_ratio = 0;
    for (int tries = 0; tries < 40; ++tries) {
      Eigen::VectorXd coef(rank);
      double predicted = 0;  // the decrease of the linearised cost: 1/2 h^T (lambda h + J^T r)
      for (int i = 0; i < rank; ++i) {
        coef[i] = s[i] * Utr[i] / (s[i] * s[i] + lambda);
        predicted += 0.5 * coef[i] * (lambda * coef[i] + s[i] * Utr[i]);
      }
      step_s = svd.matrixV().leftCols(rank) * coef;
      p_new = p;
      for (int c = 0; c < L; ++c) p_new[sel[static_cast<std::size_t>(c)]] += step_s[c] / D[c];
      try {
        residuals(p_new, r_new, cost_new);
      } catch (const Error&) {  // a compliance <= 0, a deflection that does not converge: too long a step
        cost_new = std::numeric_limits<double>::infinity();
      }
      if (std::isfinite(cost_new) && cost_new <= cost) {
        accepted = true;
        gain_ratio = predicted > 0 ? (cost - cost_new) / predicted : 1.0;
        break;
      }
      lambda *= nu;  // Nielsen's damping update: grow faster after each failure in a row
      nu *= 2;
    }
    if (!accepted) {
      res.converged = true;
      res.message = "no step lowers the cost: a minimum (to rounding)";
      break;
    }
    const double previous = cost;
    p = p_new;
    r = r_new;
    cost = cost_new;
    jacobian(p);
    lambda *= std::max(1.0 / 3, 1 - std::pow(2 * gain_ratio - 1, 3));
    nu = 2;
    record(it, lambda);
    factor();
    if (step_s.norm() < o.tolerance * (1 + (D.asDiagonal() * Eigen::VectorXd(p(sel))).norm()) ||
        previous - cost <= o.tolerance * previous || cost < 1e-30) {
      res.converged = true;
      res.message = cost < 1e-30 ? "the measurements are fitted exactly" : "converged: the step or the cost change fell below the tolerance";
      break;
    }
  }
  res.robot = pr.robot.with_parameters(p.head(np));
  if (pr.compliance) res.compliance = pr.compliance_at(p);
  // residuals per sample: positions, then (poses) orientations in rad
  const int width = samples.front().has_orientation ? 6 : 3;
  res.residuals.resize(K, width);
  int row = 0;
  for (int k = 0; k < K; ++k) {
    const int mk = rows_per(samples[static_cast<std::size_t>(k)]);
    res.residuals.row(k).head(mk) = r.segment(row, mk).transpose();
    if (mk == 6) res.residuals.row(k).tail<3>() /= o.orientation_weight;
    row += mk;
  }
  // covariance sigma^2 (J^T W J)^+ on the identifiable subspace, and identifiability
  const Eigen::VectorXd& s = svd.singularValues();
  const Eigen::MatrixXd Vr = svd.matrixV().leftCols(rank);
  const double dof = std::max(1, m - rank);
  const double sigma2 = (wrow.cwiseProduct(r)).squaredNorm() / dof;
  Eigen::MatrixXd cov_s = Vr * s.head(rank).cwiseInverse().cwiseAbs2().asDiagonal() * Vr.transpose() * sigma2;
  // back from the scaled parameters, and from compliances c to stiffness k = 1/c (dk/dc = -k^2)
  Eigen::VectorXd G = D.cwiseInverse();
  res.estimates = p(sel);
  for (int c = 0; c < L; ++c)
    if (sel[static_cast<std::size_t>(c)] >= np) {
      res.estimates[c] = 1 / res.estimates[c];
      G[c] *= -res.estimates[c] * res.estimates[c];
    }
  res.covariance = G.asDiagonal() * cov_s * G.asDiagonal();
  Identifiability& id = res.identifiability;
  id.singular_values = s;
  id.rank = rank;
  id.null_combinations = svd.matrixV().rightCols(L - rank);
  for (int c = 0; c < L; ++c)
    if (L > rank && id.null_combinations.row(c).squaredNorm() > 1e-2) id.unidentifiable.push_back(res.parameter_names[static_cast<std::size_t>(c)]);
  const Eigen::VectorXd sd = res.covariance.diagonal().cwiseMax(0).cwiseSqrt();
  res.standard_errors = sd;
  id.correlation = Eigen::MatrixXd::Zero(L, L);
  for (int a = 0; a < L; ++a)
    for (int b = 0; b < L; ++b)
      if (sd[a] > 0 && sd[b] > 0) id.correlation(a, b) = res.covariance(a, b) / (sd[a] * sd[b]);
  if (rank > 0) {
    double log_sum = 0;
    for (int i = 0; i < rank; ++i) log_sum += std::log(s[i]);
    id.O1 = std::exp(log_sum / rank) / std::sqrt(static_cast<double>(m));
    id.O2 = s[rank - 1] / s[0];
    id.O3 = s[rank - 1];
    id.O4 = s[rank - 1] * s[rank - 1] / s[0];
  }
  return res;
}

/// Compliance-aware: the linear-spring model first (its Jacobian is the exact one of its residuals,
/// so Gauss-Newton converges fast), then (exact) the engine's static deflection from there (the two
/// differ by O(delta^2): a few iterations). A stiffness the linear fit finds <= 0 is a spring the data
/// do not support (a joint gravity hardly loads): it is held at its starting value, named, and the
/// linear fit repeated without it.
CalibrationResult run(const Problem& pr, const std::vector<Sample>& samples, const CalibrationOptions& o) {
  if (!pr.compliance) return solve(pr, samples, o, false);
  const std::vector<std::string> names = pr.names();
  std::vector<int> frozen;
  std::string held;
  CalibrationResult first;
  for (;;) {
    first = solve(pr, samples, o, false, frozen);
    const Eigen::VectorXd P = Problem{first.robot, &*first.compliance}.start();
    const std::size_t before = frozen.size();
    for (int k = pr.np(); k < pr.size(); ++k)
      if (!(P[k] > 0) && std::find(frozen.begin(), frozen.end(), k) == frozen.end()) {
        frozen.push_back(k);
        held += (held.empty() ? "" : ", ") + names[static_cast<std::size_t>(k)];
      }
    if (frozen.size() == before) break;
  }
  const std::string note = held.empty() ? "" : "; held at the starting value (the fit made it <= 0: the data do not "
                                               "support a spring there): " + held;
  if (o.deflection == CalibrationOptions::Deflection::Linear) {
    first.message += note;
    return first;
  }
  CalibrationOptions rest = o;
  rest.parameters = first.parameter_names;
  CalibrationResult res = solve(Problem{first.robot, &*first.compliance}, samples, rest, true, frozen);
  const int linear_iterations = static_cast<int>(first.iterations.size()) - 1;
  for (CalibrationIteration& it : res.iterations) it.iteration += linear_iterations;
  res.iterations.erase(res.iterations.begin());  // the linear fit's last is the exact one's start
  first.iterations.insert(first.iterations.end(), res.iterations.begin(), res.iterations.end());
  res.iterations = std::move(first.iterations);
  res.message = "linear springs: " + std::to_string(linear_iterations) + " iterations, then the exact deflection: " +
                res.message + note;
  return res;
}

}  // namespace

CalibrationResult calibrate(const DhRobot& nominal, const Eigen::MatrixXd& q_samples, const Eigen::MatrixXd& positions,
                            const CalibrationOptions& options) {
  if (positions.cols() != 3)
    throw ArgumentError(std::string(kFn) + ": positions must be K x 3 (m), got " + std::to_string(positions.rows()) +
                        " x " + std::to_string(positions.cols()));
  check_samples(nominal, q_samples, positions.rows());
  std::vector<Sample> samples(static_cast<std::size_t>(positions.rows()));
  for (Eigen::Index k = 0; k < positions.rows(); ++k) {
    if (!positions.row(k).allFinite())
      throw ArgumentError(std::string(kFn) + ": measurement " + std::to_string(k) + " is not finite");
    samples[static_cast<std::size_t>(k)].q = q_samples.row(k).transpose();
    samples[static_cast<std::size_t>(k)].position = positions.row(k).transpose();
  }
  return run(Problem{nominal, options.compliance ? &*options.compliance : nullptr}, samples, options);
}

CalibrationResult calibrate(const DhRobot& nominal, const Eigen::MatrixXd& q_samples, const std::vector<SE3>& poses,
                            const CalibrationOptions& options) {
  const Eigen::Index K = static_cast<Eigen::Index>(poses.size());
  check_samples(nominal, q_samples, K);
  std::vector<Sample> samples(poses.size());
  for (Eigen::Index k = 0; k < K; ++k) {
    const SE3& T = poses[static_cast<std::size_t>(k)];
    if (!T.R.allFinite() || !T.p.allFinite())
      throw ArgumentError(std::string(kFn) + ": measurement " + std::to_string(k) + " is not finite");
    Sample& s = samples[static_cast<std::size_t>(k)];
    s.q = q_samples.row(k).transpose();
    s.position = T.p;
    s.has_orientation = true;
    s.R = T.R;
  }
  return run(Problem{nominal, options.compliance ? &*options.compliance : nullptr}, samples, options);
}

}  // namespace flexdyn
