// Articulated-body forward dynamics (RBDA §7.3, Featherstone's FDab.m):
// ddq = M(q)^{-1} (tau - C(q, v) v - g(q) + sum_i J_i^T fext_i), in O(n).
// All quantities are expressed in the joint frames. The armature (model/model.hpp) enters
// as D = S^T I^A S + diag(armature), as in Pinocchio.
#pragma once
#include "flexdyn/config.hpp"
#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "flexdyn/algorithm/check.hpp"
#include "flexdyn/model/magnitudes.hpp"
#include "flexdyn/model/joint_motion.hpp"

namespace flexdyn {

/// A joint's articulated-body inertia counts as singular when D = S^T I^A S is at most this
/// fraction of the size of I^A in the joint's units (the trace of its angular block for a revolute
/// joint, of its linear block for a prismatic one; D is at most that trace), and a free flyer's
/// when a Cholesky pivot of I^A is at most this fraction of the trace of the block (linear or
/// angular) of its diagonal entry.
/// Round-off leaves about 1e-16; physical bodies stay far above (a rod about its own axis:
/// (radius / length)^2). Nearly massless links are not refused: the Pinocchio users' model of a
/// compliant joint (six joints with 1e-12 kg m^2 links between them, bench/timing.cpp) has
/// D / size ~ 1e-12 where two of its axes coincide, and ABA on it is well defined; the URDF loader
/// warns from 1e-10 on (io/inertia_checks.hpp).
constexpr double kAbaSingularRatio = 1e-14;

/// Whether aba accepts the pivot D = S^T I^A S (+ armature) of a 1-dof joint whose I^A has
/// `size` (articulated_size): D above kAbaSingularRatio * size, and at least kMinPositiveInertia
/// (kg m^2 or kg, model/magnitudes.hpp: below it 1 / D overflows for ordinary forces). `margin` > 1
/// asks for that much room above aba's limit (the URDF loader's check, which sees only two
/// configurations of the aba calls to come).
inline bool aba_accepts_pivot(double D, double size, double margin = 1) {
  return D > margin * kAbaSingularRatio * size && D >= kMinPositiveInertia;
}

/// The first Cholesky pivot L_kk^2 of a free flyer's D = I^A + diag(armature) that aba refuses, or
/// -1 when it accepts them all (`llt` is D's factorization); `pivot` and `size` receive the refused
/// pivot and the trace of its block (linear for k < 3, angular otherwise). Plain doubles.
template <typename S>
inline int aba_refused_free_flyer_pivot(const Eigen::LLT<Matrix6<S>>& llt, const Matrix6<S>& D, double& pivot,
                                        double& size, double margin = 1) {
  const Matrix6<S>& L = llt.matrixLLT();
  const double trace[2] = {value_of(D(0, 0)) + value_of(D(1, 1)) + value_of(D(2, 2)),
                           value_of(D(3, 3)) + value_of(D(4, 4)) + value_of(D(5, 5))};
  for (int k = 0; k < 6; ++k) {
    const double l = value_of(L(k, k));
    if (!aba_accepts_pivot(l * l, trace[k / 3], margin)) {
      pivot = l * l;
      size = trace[k / 3];
      return k;
    }
  }
  return -1;
}

namespace detail {

/// The error of aba about joint `joint` (the message is built only when it is thrown). `pivot` is
/// D = S^T I^A S (1 dof) or a Cholesky pivot of its D (a multi-dof joint: `block` names its kind,
/// "free flyer" or "planar joint"; nullptr for 1 dof), `size` what it was compared with; a
/// multi-dof joint whose Cholesky factorization failed passes NaN for both.
#if defined(__GNUC__) || defined(__clang__)
[[gnu::cold, gnu::noinline]]
#endif
[[noreturn]] inline void throw_singular_articulated_inertia(const std::string& joint, const char* block,
                                                            double pivot, double size) {
  const bool free_flyer = block != nullptr;
  std::ostringstream os;
  os.precision(3);
  const bool negative = std::isnan(pivot) || pivot < -kAbaSingularRatio * size;
  const bool tiny = pivot > kAbaSingularRatio * size && pivot < kMinPositiveInertia;
  os << "aba: the mass matrix is " << (negative ? "not positive definite" : "singular") << " about joint '" << joint
     << "', so forward dynamics is undefined there: ";
  if (free_flyer && std::isnan(pivot))
    os << "the articulated-body inertia of the " << block << " is not positive definite (its Cholesky factorization fails)";
  else if (tiny)
    os << (free_flyer ? std::string("a Cholesky pivot of the ") + block + "'s articulated-body inertia is "
                      : std::string("the articulated-body inertia about its axis, D = S^T I^A S = "))
       << pivot << ", is below " << kMinPositiveInertia
       << " (kg m^2 or kg), the smallest inertia whose reciprocal double precision carries through the algorithm";
  else if (free_flyer)
    os << "the articulated-body inertia of the " << block << " is singular (a Cholesky pivot is " << pivot
       << ", against a trace of " << size << " of its block)";
  else
    os << "the articulated-body inertia about its axis, D = S^T I^A S = " << pivot << ", is "
       << (negative ? "negative" : "not positive") << " (the size of I^A in the same units is " << size << ")";
  os << (negative ? "; the bodies it moves have inertias that make its kinetic energy negative"
                  : "; the bodies it moves carry no mass or inertia that its motion could act on")
     << " (loading a URDF with repair = InertiaRepair::Clamp, Python repair=\"clamp\", makes inertias consistent and "
        "gives the bodies of such joints a tiny inertia)";
  throw ModelError(os.str());
}

/// Size of an articulated inertia in the units of D = S^T I^A S (|S| = 1): the trace of its
/// linear block (prismatic) or angular block (revolute). Plain doubles: no operation of S.
template <typename S>
inline double articulated_size(const JointModelTpl<S>& jm, const Matrix6<S>& Ia) {
  const int k = jm.type == JointType::Prismatic ? 0 : 3;
  return value_of(Ia(k, k)) + value_of(Ia(k + 1, k + 1)) + value_of(Ia(k + 2, k + 2));
}

/// Backward step of joint i with NV degrees of freedom (1, 3 for a planar joint, 6 for a free flyer).
template <int NV, typename S>
inline void aba_backward_step(const ModelTpl<S>& model, DataTpl<S>& data, int i,
                              const typename ModelTpl<S>::ConstVectorRef& tau,
                              const VectorX<S>* prescribed_qdd = nullptr) {
  const auto& jm = model.joints[i];
  const int iv = jm.idx_v;
  Matrix6<S>& Ia = data.Yaba[i];
  Vector6<S>& pa = data.pA[i];
  Eigen::Matrix<S, 6, NV> U;
  Eigen::Matrix<S, NV, NV> Dinv;
  Eigen::Matrix<S, NV, 1> u;
  if (prescribed_qdd) {  // no solve about a joint whose acceleration is given
    const int p = model.parents[i];
    if (p == 0) return;
    const Vector6<S> pa_child = pa + Ia * (data.c[i] + joint_motion(jm, *prescribed_qdd));
    data.Yaba[p] += transform_inertia_matrix(data.liMi[i], Ia);
    data.pA[p] += data.liMi[i].act_force(pa_child);
    return;
  }
  if constexpr (NV == 1) {
    U = matrix_times_subspace(jm, Ia);          // U = I^A S
    S D = joint_project(jm, Vector6<S>(U));     // D = S^T U (+ armature: the rotor's N^2 I_a)
    double size = articulated_size(jm, Ia);
    if (value_of(model.armature[iv]) != 0) {
      D += model.armature[iv];
      size += value_of(model.armature[iv]);
    }
    // singular (or indefinite) articulated inertia: a named error instead of a division by ~0.
    // One comparison of doubles per joint (no operation of S, nothing allocated unless it throws).
    if (!aba_accepts_pivot(value_of(D), size))
      throw_singular_articulated_inertia(model.names[i], nullptr, value_of(D), size);
    Dinv(0, 0) = S(1) / D;
    u[0] = tau[iv] - joint_project(jm, pa);     // u = tau - S^T p^A
  } else if constexpr (NV == 3) {
    // a planar joint: U = I^A S, D = S^T U + diag(armature), its Cholesky pivots checked against the
    // trace of D's translational and rotational parts
    U = Ia * jm.S_planar;
    Eigen::Matrix<S, 3, 3> D = jm.S_planar.transpose() * U;
    for (int k = 0; k < 3; ++k) D(k, k) += model.armature[iv + k];
    const Eigen::LLT<Eigen::Matrix<S, 3, 3>> llt(D);
    if (llt.info() != Eigen::Success) {
      constexpr double nan = std::numeric_limits<double>::quiet_NaN();
      throw_singular_articulated_inertia(model.names[i], "planar joint", nan, nan);
    }
    const double size[2] = {value_of(D(0, 0)) + value_of(D(1, 1)), value_of(D(2, 2))};
    for (int k = 0; k < 3; ++k) {
      const double l = value_of(llt.matrixLLT()(k, k));
      if (!aba_accepts_pivot(l * l, size[k / 2])) throw_singular_articulated_inertia(model.names[i], "planar joint", l * l, size[k / 2]);
    }
    Dinv = llt.solve(Eigen::Matrix<S, 3, 3>::Identity());
    u = tau.template segment<3>(iv) - jm.S_planar.transpose() * pa;
  } else {
    // A free flyer (S = 1): without armature its body's absolute acceleration is
    // (I^A)^-1 (tau - p^A), whatever the parent does. Keep the Cholesky factor of
    // D = I^A + diag(armature) (in the Dinv block) for the forward pass.
    bool armature = false;
    for (int k = 0; k < 6; ++k) armature = armature || value_of(model.armature[iv + k]) != 0;
    Matrix6<S> Dfull = Ia;
    if (armature) Dfull.diagonal() += model.armature.template segment<6>(iv);
    Eigen::LLT<Matrix6<S>> llt(Dfull);
    if (llt.info() != Eigen::Success) {
      constexpr double nan = std::numeric_limits<double>::quiet_NaN();
      throw_singular_articulated_inertia(model.names[i], "free flyer", nan, nan);
    }
    // pivots L_kk^2 (Schur complements) against the trace of their block (linear or angular): doubles only
    double pivot = 0, size = 0;
    if (aba_refused_free_flyer_pivot(llt, Dfull, pivot, size) >= 0)
      throw_singular_articulated_inertia(model.names[i], "free flyer", pivot, size);
    data.Dinv.template block<6, 6>(iv, 0) = llt.matrixL();
    data.u.template segment<6>(iv) = tau.template segment<6>(iv) - pa;
    const int p = model.parents[i];
    if (!armature) {
      // It transmits no inertia: I^a = I^A - I^A (I^A)^-1 I^A = 0 and p^a = p^A + u = tau,
      // so the parent only receives the joint's wrench (a free body, as in the seed's Fig 8.2).
      if (p > 0) data.pA[p] += data.liMi[i].act_force(Vector6<S>(tau.template segment<6>(iv)));
      return;
    }
    if (p == 0) return;
    // with armature the general step with U = I^A: I^a = I^A - I^A D^-1 I^A, p^a = p^A + I^a c + I^A D^-1 u
    const Matrix6<S> DinvIa = llt.solve(Ia);
    const Matrix6<S> Ia_child = Ia - Ia * DinvIa;
    const Vector6<S> pa_child =
        pa + Ia_child * data.c[i] + DinvIa.transpose() * Vector6<S>(data.u.template segment<6>(iv));
    data.Yaba[p] += transform_inertia_matrix(data.liMi[i], Ia_child);
    data.pA[p] += data.liMi[i].act_force(pa_child);
    return;
  }
  data.U.template middleCols<NV>(iv) = U;
  data.Dinv.template block<NV, NV>(iv, 0) = Dinv;
  data.u.template segment<NV>(iv) = u;
  const int p = model.parents[i];
  if (p == 0) return;
  const Eigen::Matrix<S, 6, NV> UDinv = U * Dinv;
  const Matrix6<S> Ia_child = Ia - UDinv * U.transpose();           // I^a = I^A - U D^-1 U^T
  const Vector6<S> pa_child = pa + Ia_child * data.c[i] + UDinv * u;  // p^a = p^A + I^a c + U D^-1 u
  data.Yaba[p] += transform_inertia_matrix(data.liMi[i], Ia_child);
  data.pA[p] += data.liMi[i].act_force(pa_child);
}

/// Forward step of joint i: ddq_i = D^-1 (u - U^T a'),  a_i = a' + S ddq_i.
template <int NV, typename S>
inline void aba_forward_step(const ModelTpl<S>& model, DataTpl<S>& data, int i,
                             const VectorX<S>* prescribed_qdd = nullptr) {
  const auto& jm = model.joints[i];
  const int iv = jm.idx_v;
  const Vector6<S> a_prime =
      data.liMi[i].act_inv_motion(data.a_gf[model.parents[i]]) + data.c[i];
  if (prescribed_qdd) {  // hybrid dynamics: a_i from the given qdd, tau_i = S^T (I^A a_i + p^A) + armature qdd
    data.ddq.template segment<NV>(iv) = prescribed_qdd->template segment<NV>(iv);
    data.a_gf[i] = a_prime + joint_motion(jm, data.ddq);
    joint_project(jm, Vector6<S>(data.Yaba[i] * data.a_gf[i] + data.pA[i]), data.tau);
    for (int k = iv; k < iv + NV; ++k)
      if (value_of(model.armature[k]) != 0) data.tau[k] += model.armature[k] * data.ddq[k];
    return;
  }
  if constexpr (NV == 6) {
    const Matrix6<S> L = data.Dinv.template block<6, 6>(iv, 0);  // Cholesky factor of D = I^A + diag(armature)
    bool armature = false;
    for (int k = 0; k < 6; ++k) armature = armature || value_of(model.armature[iv + k]) != 0;
    if (armature) {  // qdd = D^-1 (u - I^A a'), a_i = a' + qdd
      Vector6<S> qdd = L.template triangularView<Eigen::Lower>().solve(
          Vector6<S>(data.u.template segment<6>(iv) - data.Yaba[i] * a_prime));
      L.transpose().template triangularView<Eigen::Upper>().solveInPlace(qdd);
      data.ddq.template segment<6>(iv) = qdd;
      data.a_gf[i] = a_prime + qdd;
      return;
    }
    // a_i = (I^A)^-1 u by two triangular solves, qdd = a_i - a'
    Vector6<S> a_i = L.template triangularView<Eigen::Lower>().solve(Vector6<S>(data.u.template segment<6>(iv)));
    L.transpose().template triangularView<Eigen::Upper>().solveInPlace(a_i);
    data.ddq.template segment<6>(iv) = a_i - a_prime;
    data.a_gf[i] = a_i;
    return;
  }
  const Eigen::Matrix<S, NV, 1> qdd =
      data.Dinv.template block<NV, NV>(iv, 0) *
      (data.u.template segment<NV>(iv) - data.U.template middleCols<NV>(iv).transpose() * a_prime);
  data.ddq.template segment<NV>(iv) = qdd;
  data.a_gf[i] = a_prime + joint_motion(jm, data.ddq);
}

template <typename S>
const VectorX<S>& aba_impl(const ModelTpl<S>& model, DataTpl<S>& data,
                           const typename ModelTpl<S>::ConstVectorRef& q,
                           const typename ModelTpl<S>::ConstVectorRef& v,
                           const typename ModelTpl<S>::ConstVectorRef& tau,
                           const AlignedVector<Vector6<S>>* fext,
                           const VectorX<S>* qdd_given = nullptr, const std::vector<bool>* prescribed = nullptr) {
  check_data(model, data, "aba");
  check_size<S>(q, model.nq, "q", "aba");
  check_size<S>(v, model.nv, "v", "aba");
  check_size<S>(tau, model.nv, "tau", "aba");
  if (fext && static_cast<int>(fext->size()) != model.njoints)
    throw ArgumentError("aba: fext has " + std::to_string(fext->size()) +
                        " entries, expected one per joint (" + std::to_string(model.njoints) + ")");
  if (fext) check_forces(*fext, "aba");
  // Pass 1: velocities, velocity-product accelerations, rigid-body inertias and bias forces.
  data.v[0].setZero();
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    data.liMi[i] = joint_transform(jm, model.placements[i], q);
    const Vector6<S> vJ = joint_motion(jm, v);
    data.v[i] = data.liMi[i].act_inv_motion(data.v[model.parents[i]]) + vJ;
    data.c[i] = motion_cross<S>(data.v[i], vJ);
    const InertiaTpl<S>& I = model.inertias[i];
    data.Yaba[i] = I.matrix();
    data.pA[i] = force_cross<S>(data.v[i], I * data.v[i]);
    if (fext) data.pA[i] -= (*fext)[i];
  }
  // Pass 2: articulated-body inertias, leaves to root.
  for (int i = model.njoints - 1; i > 0; --i) {
    const VectorX<S>* given = (prescribed && (*prescribed)[i]) ? qdd_given : nullptr;
    if (model.joints[i].type == JointType::FreeFlyer) aba_backward_step<6>(model, data, i, tau, given);
    else if (model.joints[i].type == JointType::Planar) aba_backward_step<3>(model, data, i, tau, given);
    else aba_backward_step<1>(model, data, i, tau, given);
  }
  // Pass 3: accelerations, root to leaves (a_0 = -g).
  data.a_gf[0] = -model.gravity;
  for (int i = 1; i < model.njoints; ++i) {
    const VectorX<S>* given = (prescribed && (*prescribed)[i]) ? qdd_given : nullptr;
    if (model.joints[i].type == JointType::FreeFlyer) aba_forward_step<6>(model, data, i, given);
    else if (model.joints[i].type == JointType::Planar) aba_forward_step<3>(model, data, i, given);
    else aba_forward_step<1>(model, data, i, given);
  }
  detail::check_result(data.ddq, "ddq", "aba");
  return data.ddq;
}

}  // namespace detail

/// Hybrid dynamics (RBDA §9.2) in O(n): joints with prescribed[i] = true move with the given
/// accelerations qdd (their entries of tau are ignored); the others are driven by tau.
/// Results: data.ddq (all joints), data.tau for the prescribed joints (the forces they need).
template <typename S>
const VectorX<S>& hybrid_dynamics(const ModelTpl<S>& model, DataTpl<S>& data,
                                  const typename ModelTpl<S>::ConstVectorRef& q,
                                  const typename ModelTpl<S>::ConstVectorRef& v,
                                  const typename ModelTpl<S>::ConstVectorRef& tau, const VectorX<S>& qdd,
                                  const std::vector<bool>& prescribed) {
  detail::check_size<S>(qdd, model.nv, "qdd", "hybrid_dynamics");
  if (static_cast<int>(prescribed.size()) != model.njoints)
    throw ArgumentError("hybrid_dynamics: prescribed needs one flag per joint (" + std::to_string(model.njoints) + ")");
  return detail::aba_impl<S>(model, data, q, v, tau, nullptr, &qdd, &prescribed);
}

/// Joint accelerations for torques tau at state (q, v) (result in data.ddq).
template <typename S>
const VectorX<S>& aba(const ModelTpl<S>& model, DataTpl<S>& data,
                      const typename ModelTpl<S>::ConstVectorRef& q,
                      const typename ModelTpl<S>::ConstVectorRef& v,
                      const typename ModelTpl<S>::ConstVectorRef& tau) {
  return detail::aba_impl<S>(model, data, q, v, tau, nullptr);
}

/// As aba, with external spatial forces fext[i] on body i, expressed in joint frame i.
template <typename S>
const VectorX<S>& aba(const ModelTpl<S>& model, DataTpl<S>& data,
                      const typename ModelTpl<S>::ConstVectorRef& q,
                      const typename ModelTpl<S>::ConstVectorRef& v,
                      const typename ModelTpl<S>::ConstVectorRef& tau,
                      const AlignedVector<Vector6<S>>& fext) {
  return detail::aba_impl<S>(model, data, q, v, tau, &fext);
}

// double versions are compiled in src/ (see config.hpp)
FLEXDYN_EXTERN_TEMPLATE const VectorX<double>& aba<double>(const Model&, Data&, const VecRefD&, const VecRefD&, const VecRefD&);
FLEXDYN_EXTERN_TEMPLATE const VectorX<double>& aba<double>(const Model&, Data&, const VecRefD&, const VecRefD&, const VecRefD&, const AlignedVector<Vector6<double>>&);

}  // namespace flexdyn
