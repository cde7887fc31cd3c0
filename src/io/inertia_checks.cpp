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


/// A free flyer's I^A (+ armature) must be positive definite: judged after scaling I^C to a unit
/// diagonal (lowest eigenvalue against kSingular), and by aba's Cholesky pivots (round_off).
static bool check_free_flyer(const Matrix6<double>& IA, const Matrix6<double>& IC, Singular& s) {
  const Vector6<double> d = IC.diagonal();
  double lowest = 0;
  if ((d.array() > 0).all()) {
    const Vector6<double> w = d.cwiseSqrt().cwiseInverse();
    const Matrix6<double> A = w.asDiagonal() * IA * w.asDiagonal();
    lowest = Eigen::SelfAdjointEigenSolver<Matrix6<double>>(A, Eigen::EigenvaluesOnly).eigenvalues()[0];
  }
  s.negative = lowest < -kSingular;
  if (!(lowest > kSingular)) return false;
  const Eigen::LLT<Matrix6<double>> llt(IA);
  if (llt.info() != Eigen::Success) return s.negative = true, false;
  s.round_off = aba_refused_free_flyer_pivot(llt, IA, s.pivot, s.size, kAbaMargin) >= 0;
  return !s.round_off;
}

/// A planar joint's D = S^T I^A S + diag(armature) (3 x 3) must be positive definite: judged after
/// scaling by the diagonal of S^T I^C S (lowest eigenvalue against kSingular), and by aba's
/// Cholesky pivots (round_off, against the trace of D's translational and rotational parts).
static bool check_planar(const Matrix3<double>& D, const Matrix3<double>& DC, Singular& s) {
  const Vector3<double> d = DC.diagonal();
  double lowest = 0;
  if ((d.array() > 0).all()) {
    const Vector3<double> w = d.cwiseSqrt().cwiseInverse();
    const Matrix3<double> A = w.asDiagonal() * D * w.asDiagonal();
    lowest = Eigen::SelfAdjointEigenSolver<Matrix3<double>>(A, Eigen::EigenvaluesOnly).eigenvalues()[0];
  }
  s.negative = lowest < -kSingular;
  if (!(lowest > kSingular)) return false;
  const Eigen::LLT<Matrix3<double>> llt(D);
  if (llt.info() != Eigen::Success) return s.negative = true, false;
  const double size[2] = {D(0, 0) + D(1, 1), D(2, 2)};
  for (int k = 0; k < 3; ++k) {
    const double l = llt.matrixLLT()(k, k);
    if (!aba_accepts_pivot(l * l, size[k / 2], kAbaMargin)) {
      s.pivot = l * l;
      s.size = size[k / 2];
      s.round_off = true;
      return false;
    }
  }
  return true;
}

std::vector<Singular> singular_joints(const Model& model, const VectorX<double>& q) {
  const int n = model.njoints;
  AlignedVector<Matrix6<double>> IA(static_cast<std::size_t>(n)), IC(static_cast<std::size_t>(n));
  for (int i = 1; i < n; ++i) IA[i] = IC[i] = model.inertias[i].matrix();
  std::vector<Singular> singular;
  for (int i = n - 1; i > 0; --i) {
    const auto& jm = model.joints[i];
    const int parent = model.parents[i];
    Singular s{i, false};
    if (jm.type == JointType::FreeFlyer) {
      const Vector6<double> armature = model.armature.segment<6>(jm.idx_v);
      if (!check_free_flyer(IA[i] + Matrix6<double>(armature.asDiagonal()), IC[i] + Matrix6<double>(armature.asDiagonal()), s))
        singular.push_back(s);
      continue;  // a free flyer passes no inertia to its parent (see aba.hpp); armature or not, for the check
    }
    if (jm.type == JointType::Planar) {
      const Eigen::Matrix<double, 6, 3> U = IA[i] * jm.S_planar;
      const Vector3<double> arm = model.armature.segment<3>(jm.idx_v);
      const Matrix3<double> D = jm.S_planar.transpose() * U + Matrix3<double>(arm.asDiagonal());
      const Matrix3<double> DC = jm.S_planar.transpose() * IC[i] * jm.S_planar + Matrix3<double>(arm.asDiagonal());
      const bool ok = check_planar(D, DC, s);
      if (!ok) singular.push_back(s);
      if (parent == 0) continue;
      const SE3 X = joint_transform(jm, model.placements[i], q);
      const Matrix6<double> Ia = ok ? Matrix6<double>(IA[i] - U * D.llt().solve(U.transpose())) : IA[i];
      IA[parent] += transform_inertia_matrix(X, Ia);
      IC[parent] += transform_inertia_matrix(X, IC[i]);
      continue;
    }
    const Vector6<double> U = matrix_times_subspace(jm, IA[i]);
    const double armature = model.armature[jm.idx_v];
    const double D = joint_project(jm, U) + armature;
    const double scale = joint_project(jm, Vector6<double>(matrix_times_subspace(jm, IC[i]))) + armature;
    s.pivot = D;
    s.size = detail::articulated_size(jm, IA[i]) + armature;
    const bool regular = scale > 0 && D > kSingular * scale;
    s.negative = D < -kSingular * scale;
    s.round_off = regular && !aba_accepts_pivot(D, s.size, kAbaMargin);
    const bool ok = regular && !s.round_off;
    if (!ok) singular.push_back(s);
    if (parent == 0) continue;
    const SE3 X = joint_transform(jm, model.placements[i], q);
    const Matrix6<double> Ia = ok ? Matrix6<double>(IA[i] - U * U.transpose() / D) : IA[i];
    IA[parent] += transform_inertia_matrix(X, Ia);
    IC[parent] += transform_inertia_matrix(X, IC[i]);
  }
  std::reverse(singular.begin(), singular.end());
  return singular;
}

std::vector<Singular> singular_everywhere(const Model& model) {
  if (model.nv == 0) return {};
  std::mt19937 rng(kCheckSeed);
  const std::vector<Singular> first = singular_joints(model, random_configuration(model, rng));
  const std::vector<Singular> second = singular_joints(model, random_configuration(model, rng));
  // per joint: what each configuration found (null: regular there)
  std::vector<const Singular*> at_first(static_cast<std::size_t>(model.njoints), nullptr), at_second(at_first);
  for (const Singular& s : first) at_first[s.joint] = &s;
  for (const Singular& t : second) at_second[t.joint] = &t;
  std::vector<Singular> found;  // in joint order: singular at both, or refused by aba's test at either
  for (int i = 1; i < model.njoints; ++i) {
    const Singular* s = at_first[i];
    const Singular* t = at_second[i];
    if (!s && !t) continue;
    if ((s && s->round_off) || (t && t->round_off)) {
      found.push_back(s && s->round_off ? *s : *t);
    } else if (s && t) {
      found.push_back({i, false});
    } else {
      continue;  // singular at one configuration only: a kinematic singularity there
    }
    found.back().negative = (s && s->negative) || (t && t->negative);
  }
  return found;
}


}  // namespace urdf_inertia
}  // namespace flexdyn
