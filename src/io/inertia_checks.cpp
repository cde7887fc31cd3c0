// The inertia checks of the URDF loader (inertia_checks.hpp).
#include "inertia_checks.hpp"

#include <algorithm>
#include <random>
#include <sstream>

#include "flexdyn/algorithm/aba.hpp"
#include "flexdyn/model/configuration.hpp"
#include "flexdyn/model/joint_motion.hpp"
#include "flexdyn/spatial/inertia.hpp"

namespace flexdyn {
namespace urdf_inertia {

/// Principal moments below this are round-off (see io/urdf.hpp).
double round_off(const Vector3<double>& moments, double mass) {
  return kRoundOff * moments.cwiseAbs().maxCoeff() + mass * kRoundOffLength * kRoundOffLength;
}

std::string moments_list(const Vector3<double>& m) {
  std::ostringstream os;
  os << "principal moments " << m[0] << ", " << m[1] << ", " << m[2] << " kg m^2";
  return os.str();
}
std::string moments_text(const Vector3<double>& m) { return "(" + moments_list(m) + ")"; }

/// InertiaRepair::Clamp: second moments s_k = tr/2 - l_k raised to s_min, l'_k = sum(s') - s'_k.
Matrix3<double> clamp_second_moments(const Principal& p) {
  const Vector3<double> s = Vector3<double>::Constant(p.moments.sum() / 2) - p.moments;
  const double s_min = kRepairFloor * std::max(0.0, s.maxCoeff());
  const Vector3<double> s_clamped = s.cwiseMax(s_min);
  const Vector3<double> l = Vector3<double>::Constant(s_clamped.sum()) - s_clamped;
  const Matrix3<double> I = p.axes * l.asDiagonal() * p.axes.transpose();
  return (I + I.transpose()) / 2;
}

bool is_zero(const Inertia& Y) { return Y.mass == 0 && Y.I_c.isZero(0); }


/// Joints about which the articulated-body inertia I^A (RBDA section 7.3, the backward pass of
/// ABA) is singular at q: D = S^T I^A S, compared with the same projection of the composite
/// inertia I^C of the joint's subtree (I^A <= I^C), is below kSingular. A singular joint is then
/// treated as locked, so its ancestors are judged on their own.
std::vector<Singular> singular_joints(const Model& model, const VectorX<double>& q) {
  const int n = model.njoints;
  AlignedVector<Matrix6<double>> IA(static_cast<std::size_t>(n)), IC(static_cast<std::size_t>(n));
  for (int i = 1; i < n; ++i) IA[i] = IC[i] = model.inertias[i].matrix();
  std::vector<Singular> singular;
  for (int i = n - 1; i > 0; --i) {
    const auto& jm = model.joints[i];
    const int parent = model.parents[i];
    if (jm.type == JointType::FreeFlyer) {
      // I^A must be positive definite; compared with I^C after scaling I^C to a unit diagonal.
      const Vector6<double> d = IC[i].diagonal();
      double lowest = 0;
      if ((d.array() > 0).all()) {
        const Vector6<double> w = d.cwiseSqrt().cwiseInverse();
        const Matrix6<double> A = w.asDiagonal() * IA[i] * w.asDiagonal();
        lowest = Eigen::SelfAdjointEigenSolver<Matrix6<double>>(A, Eigen::EigenvaluesOnly).eigenvalues()[0];
      }
      if (!(lowest > kSingular)) singular.push_back({i, lowest < -kSingular});
      continue;  // a free flyer passes no inertia to its parent (see aba.hpp)
    }
    const Vector6<double> U = matrix_times_subspace(jm, IA[i]);
    const double D = joint_project(jm, U);
    const double scale = joint_project(jm, Vector6<double>(matrix_times_subspace(jm, IC[i])));
    const bool ok = scale > 0 && D > kSingular * scale;
    if (!ok) singular.push_back({i, D < -kSingular * scale});
    if (parent == 0) continue;
    const SE3 X = joint_transform(jm, model.placements[i], q);
    const Matrix6<double> Ia = ok ? Matrix6<double>(IA[i] - U * U.transpose() / D) : IA[i];
    IA[parent] += transform_inertia_matrix(X, Ia);
    IC[parent] += transform_inertia_matrix(X, IC[i]);
  }
  std::reverse(singular.begin(), singular.end());
  return singular;
}

/// The joints singular at two random configurations (a joint singular at only one of them meets
/// a kinematic singularity there, which is not a modelling error), in joint order.
std::vector<Singular> singular_everywhere(const Model& model) {
  if (model.nv == 0) return {};
  std::mt19937 rng(kCheckSeed);
  const std::vector<Singular> first = singular_joints(model, random_configuration(model, rng));
  if (first.empty()) return {};
  const std::vector<Singular> second = singular_joints(model, random_configuration(model, rng));
  std::vector<int> negative_at_second(static_cast<std::size_t>(model.njoints), -1);  // -1: regular there
  for (const Singular& t : second) negative_at_second[t.joint] = t.negative;
  std::vector<Singular> both;
  for (const Singular& s : first)
    if (negative_at_second[s.joint] >= 0) both.push_back({s.joint, s.negative || negative_at_second[s.joint] > 0});
  return both;
}


}  // namespace urdf_inertia
}  // namespace flexdyn
