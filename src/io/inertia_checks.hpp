// Internal: the inertia checks of the URDF loader (io/urdf.hpp documents the thresholds and the
// repair): principal moments, the repair of inconsistent rotational inertias, and the joints about
// which the articulated-body inertia is singular. Not installed.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "flexdyn/model/model.hpp"

namespace flexdyn {
namespace urdf_inertia {

// Thresholds of the inertia checks (documented in io/urdf.hpp).
inline constexpr double kRoundOff = 1e-9;         ///< relative to the largest principal moment
inline constexpr double kRoundOffLength = 1e-6;   ///< m: the link's mass at this distance is round-off
inline constexpr double kRepairFloor = 1e-3;      ///< s_min / max_k s_k of InertiaRepair::Clamp
inline constexpr double kSingular = 1e-10;        ///< articulated / composite inertia below this: singular
inline constexpr unsigned kCheckSeed = 20240613;  ///< configurations of the singularity check
inline constexpr double kSphereMass = 1e-3;       ///< kg: what InertiaRepair::Clamp adds to a singular joint's body
inline constexpr double kSphereRadius = 1e-2;     ///< m: the radius of that solid sphere
inline constexpr double kSphereInertia = 0.4 * kSphereMass * kSphereRadius * kSphereRadius;  ///< (2/5) m r^2, kg m^2

/// Principal moments and axes of a rotational inertia (moments ascending).
struct Principal {
  Vector3<double> moments;
  Matrix3<double> axes;
  explicit Principal(const Matrix3<double>& I) {
    const Eigen::SelfAdjointEigenSolver<Matrix3<double>> es(I);
    moments = es.eigenvalues();
    axes = es.eigenvectors();
  }
};

/// Principal moments below this are round-off (see io/urdf.hpp).
double round_off(const Vector3<double>& moments, double mass);
/// "principal moments a, b, c kg m^2", and the same in parentheses.
std::string moments_list(const Vector3<double>& m);
std::string moments_text(const Vector3<double>& m);
/// InertiaRepair::Clamp: second moments s_k = tr/2 - l_k raised to s_min, l'_k = sum(s') - s'_k.
Matrix3<double> clamp_second_moments(const Principal& p);
bool is_zero(const Inertia& Y);

/// Room the check leaves above aba's own limit (kAbaSingularRatio, algorithm/aba.hpp): a joint
/// whose pivot is within this factor of it at a configuration checked is reported, since aba runs
/// at configurations the check does not see.
inline constexpr double kAbaMargin = 100;

/// A joint about which the articulated-body inertia is not positive definite.
struct Singular {
  int joint;
  bool negative;  ///< D < 0 (an indefinite mass matrix) rather than D ~ 0 (a singular one)
  /// Refused by aba's own test (a pivot within kAbaMargin of kAbaSingularRatio times the size of
  /// I^A) although its subtree moves inertia about the joint: round-off level, not zero. `pivot`
  /// and `size` are what aba compares (D or a Cholesky pivot, and the size of I^A).
  bool round_off = false;
  double pivot = 0, size = 0;
};

/// Joints about which the articulated-body inertia I^A (RBDA section 7.3, the backward pass of
/// ABA) is singular at q: D = S^T I^A S (+ armature), compared with the same projection of the
/// composite inertia I^C of the joint's subtree (I^A <= I^C), is below kSingular, or aba's own test
/// refuses it with kAbaMargin to spare (round_off). A singular joint is then treated as locked, so
/// its ancestors are judged on their own.
std::vector<Singular> singular_joints(const Model& model, const VectorX<double>& q);
/// The joints singular at two random configurations (a joint singular at only one of them meets
/// a kinematic singularity there, which is not a modelling error), and those aba's own test refuses
/// at either (round_off: aba would raise ModelError there), in joint order.
std::vector<Singular> singular_everywhere(const Model& model);

}  // namespace urdf_inertia
}  // namespace flexdyn
