// Pose selection for calibration (calibration/calibrate.hpp): greedy D-optimal choice of poses.
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "identification_model.hpp"
#include "flexdyn/exception.hpp"

namespace flexdyn {

using namespace calibration_detail;

std::vector<int> select_poses(const DhRobot& nominal, const Eigen::MatrixXd& candidates, int K,
                              const std::optional<std::vector<std::string>>& parameters) {
  const Eigen::Index N = candidates.rows();
  check_samples(nominal, candidates, N);
  if (K < 1 || K > N)
    throw ArgumentError("select_poses: K = " + std::to_string(K) + " of " + std::to_string(N) + " candidates");
  CalibrationOptions o;
  o.parameters = parameters;
  const Problem pr{nominal, nullptr};
  const std::vector<int> sel = selection(pr, o);
  const int L = static_cast<int>(sel.size());
  // every candidate's 3 x L block, scaled by the columns' norms over all candidates
  const Eigen::VectorXd p = nominal.parameters();
  Eigen::MatrixXd J(3 * N, L);
  Eigen::VectorXd g(3);
  for (Eigen::Index k = 0; k < N; ++k) {
    Sample s;
    s.q = candidates.row(k).transpose();
    Eigen::MatrixXd Jk(3, L);
    evaluate(pr, p, s, 1.0, sel, g, Jk);
    J.middleRows<3>(3 * k) = Jk;
  }
  for (int c = 0; c < L; ++c) {
    const double nrm = J.col(c).norm();
    if (nrm > 0) J.col(c) /= nrm;
  }
  const double delta = 1e-9 * J.squaredNorm() / std::max(1, L);
  Eigen::MatrixXd M = delta * Eigen::MatrixXd::Identity(L, L);  // J^T J of the chosen poses, regularised
  std::vector<int> chosen;
  std::vector<bool> used(static_cast<std::size_t>(N), false);
  for (int pick = 0; pick < K; ++pick) {
    double best = -std::numeric_limits<double>::infinity();
    int best_k = -1;
    const Eigen::LLT<Eigen::MatrixXd> llt(M);  // once per pick, shared by every candidate
    for (Eigen::Index k = 0; k < N; ++k) {
      if (used[static_cast<std::size_t>(k)]) continue;
      const Eigen::MatrixXd Jk = J.middleRows<3>(3 * k);
      // log det(M + Jk^T Jk) = log det M + log det(1 + Jk M^-1 Jk^T): a 3 x 3 determinant
      const Eigen::MatrixXd S = Eigen::Matrix3d::Identity() + Jk * llt.solve(Jk.transpose());
      const double gain = std::log(S.determinant());
      if (gain > best) {
        best = gain;
        best_k = static_cast<int>(k);
      }
    }
    used[static_cast<std::size_t>(best_k)] = true;
    chosen.push_back(best_k);
    M += J.middleRows<3>(3 * best_k).transpose() * J.middleRows<3>(3 * best_k);
  }
  return chosen;
}

}  // namespace flexdyn
