// Jacobian performance measures (SPEC §1.1-1.2, seed ch. 2-4).
//
// Kinematic measures of an m x n task Jacobian J with singular values
// s_1 >= ... >= s_m (rank decisions: s_i <= rank_tol * max(1, s_1) counts as 0):
//   Yoshikawa manipulability   w   = sqrt(det(J J^T)) = s_1 s_2 ... s_m        (0 at singularities)
//   inverse condition number   1/k = s_m / s_1                                  (0 .. 1, scale-free)
//   condition number           k   = s_1 / s_m                                  (+inf at singularities)
//   minimum singular value     s_m                                              (task units per rad)
//   harmonic-mean index        w_h = sqrt(m / sum_i s_i^-2)                     (0 at singularities)
// The manipulability ellipsoid {J qdot : |qdot| <= 1} has semi-axes s_i along the left singular
// vectors u_i.
//
// Task spaces of a frame (Jacobian in world-aligned axes at the frame origin): translational
// (3 rows, m/rad), rotational (3 rows, rad/rad), full (6 rows), or chosen rows (a planar arm). With more task rows than joints (m > n) the m - n missing singular values are
// 0, so every measure is 0 (condition number +inf) and E_s counts those directions as lost. For the full space the angular
// rows are multiplied by a characteristic length L (m), so that every row is a velocity in m/s and
// the measures do not depend on the choice of units; the default L = 1 m.
//
// Dynamic manipulability (Yoshikawa 1985): with q_dd = M^-1 (tau - h(q, v)), the task acceleration
// is x_dd = J M^-1 tau + (J_dot v - J M^-1 h): unit torques |tau| <= 1 map onto the ellipsoid
// with the matrix J M^-1 M^-T J^T, shifted by b = J_dot v - J M^-1 h (velocity and gravity terms).
// Its measure is w_d = sqrt(det(J M^-1 M^-T J^T)).
//
// Stochastic singularity measure (SPEC §1.1): the expected squared velocity error of resolved
// motion rate control, e = (I - J J^+) x_dot_d, when the desired direction x_dot_d is a random unit
// vector with density P on the task sphere:
//   E_s = E[x^T (I - J J^+) x] = trace((I - J J^+) Sigma),   Sigma = E[x x^T]
// so a density enters only through its second moment Sigma. The uniform density has Sigma = I/m
// and E_s = (m - r)/m exactly (r = rank J). A damped least-squares variant (damping lambda, in task
// units) weights each singular direction by lambda^2 / (s_i^2 + lambda^2) instead of 0 or 1.
#pragma once
#include <Eigen/SVD>
#include <functional>
#include <string>
#include <vector>

#include "flexdyn/algorithm/jacobian.hpp"
#include "flexdyn/model/data.hpp"
#include "flexdyn/scalar/dual.hpp"

namespace flexdyn {

enum class ManipulabilityKind { Yoshikawa, InverseCondition, Condition, MinSingular, HarmonicMean };
ManipulabilityKind manipulability_kind_from_string(const std::string& s);

enum class TaskSpace { Translational, Rotational, Full };

/// The task: a space, or explicit rows of the world-aligned frame Jacobian [v; w] (0..5, e.g. {0, 2}
/// for an arm in the xz plane); angular rows are scaled by length_scale (m) in the full space and
/// when chosen explicitly.
struct Task {
  TaskSpace space = TaskSpace::Translational;
  double length_scale = 1.0;
  std::vector<int> rows;
  Task() = default;
  Task(TaskSpace s, double L = 1.0) : space(s), length_scale(L) {}  // NOLINT: a space is a task
  explicit Task(std::vector<int> r, double L = 1.0) : length_scale(L), rows(std::move(r)) {}
};
TaskSpace task_space_from_string(const std::string& s);

/// The measure of J (m x n). Throws ArgumentError for an empty or non-finite J.
double manipulability(const Eigen::MatrixXd& J, ManipulabilityKind kind = ManipulabilityKind::Yoshikawa,
                      double rank_tol = 1e-10);

struct Ellipsoid {
  Eigen::VectorXd axes;        ///< semi-axis lengths, largest first
  Eigen::MatrixXd directions;  ///< unit axis directions (columns), task space
  Eigen::VectorXd center;      ///< zero for the kinematic ellipsoid; the shift b for the dynamic one
  int rank = 0;
};
Ellipsoid manipulability_ellipsoid(const Eigen::MatrixXd& J, double rank_tol = 1e-10);

/// The rows of a world-aligned 6 x n frame Jacobian [v; w] that `task` selects (angular rows scaled).
template <typename S>
MatrixX<S> task_rows(const Matrix6X<S>& J6, const Task& task) {
  const S L(task.length_scale);
  if (!task.rows.empty()) {
    MatrixX<S> J(static_cast<Eigen::Index>(task.rows.size()), J6.cols());
    for (std::size_t k = 0; k < task.rows.size(); ++k) {
      const int r = task.rows[k];
      if (r < 0 || r > 5) throw ArgumentError("task rows must be in 0..5 ([vx vy vz wx wy wz]), got " + std::to_string(r));
      J.row(static_cast<Eigen::Index>(k)) = r >= 3 ? MatrixX<S>(J6.row(r) * L) : MatrixX<S>(J6.row(r));
    }
    return J;
  }
  switch (task.space) {
    case TaskSpace::Translational: return J6.template topRows<3>();
    case TaskSpace::Rotational: return J6.template bottomRows<3>();
    case TaskSpace::Full: {
      MatrixX<S> J = J6;
      J.template bottomRows<3>() *= L;
      return J;
    }
  }
  return J6;
}

namespace detail {
template <typename T>
struct non_deduced {
  using type = T;
};
}  // namespace detail

/// Classical acceleration [a_origin; w_dot] of a frame (world-aligned axes) at (q, v, a).
template <typename S>
Vector6<S> frame_classical_acceleration(const ModelTpl<S>& model, DataTpl<S>& data,
                                        const typename detail::non_deduced<VectorX<S>>::type& q,
                                        const typename detail::non_deduced<VectorX<S>>::type& v,
                                        const typename detail::non_deduced<VectorX<S>>::type& a, int frame) {
  forward_kinematics(model, data, q, v, a);
  const FrameTpl<S>& fr = model.frames[frame];
  const Vector6<S> vf = fr.placement.act_inv_motion(data.v[fr.parent_joint]);
  const Vector6<S> af = fr.placement.act_inv_motion(data.a[fr.parent_joint]);
  const Matrix3<S> R = data.oMi[fr.parent_joint].R * fr.placement.R;
  Vector6<S> r;
  r.template head<3>() = R * Vector3<S>(af.template head<3>() + vf.template tail<3>().cross(vf.template head<3>()));
  r.template tail<3>() = R * Vector3<S>(af.template tail<3>());
  return r;
}
/// The measure `kind` of singular values s (largest first, zeros for lost directions).
double measure_of_singular_values(const Eigen::VectorXd& s, ManipulabilityKind kind);
/// Its first-order change when the singular values change by ds.
double measure_derivative(const Eigen::VectorXd& s, const Eigen::VectorXd& ds, ManipulabilityKind kind);
/// Its first-order change when J (thin SVD `svd`, singular values s) changes by dJ:
/// ds_i = u_i^T dJ v_i (simple singular values).
double measure_derivative(const Eigen::JacobiSVD<Eigen::MatrixXd>& svd, const Eigen::VectorXd& s,
                          const Eigen::MatrixXd& dJ, ManipulabilityKind kind);

/// Task Jacobian of a frame at q (world-aligned axes at the frame origin), rows selected by `task`.
Eigen::MatrixXd task_jacobian(const Model& model, Data& data, const Eigen::VectorXd& q, int frame,
                              const Task& task = Task());

/// Derivative of the task Jacobian along dq at q, by forward-mode autodiff (md: the model cast to
/// Dual, dd its data).
Eigen::MatrixXd task_jacobian_derivative(const ModelTpl<Dual>& md, DataTpl<Dual>& dd, const Eigen::VectorXd& q,
                                         const Eigen::VectorXd& dq, int frame, const Task& task = Task());

struct DynamicManipulability {
  double measure = 0;   ///< w_d = sqrt(det(J M^-1 M^-T J^T))
  Ellipsoid ellipsoid;  ///< semi-axes and directions of J M^-1, centre b
  Eigen::MatrixXd JMinv;
};
/// The dynamic ellipsoid of x_dd = J M^-1 u + (drift - J M^-1 h) (Yoshikawa 1985, SPEC §1.2): the
/// measure, axes, directions and centre from a task Jacobian J, an SPD mass matrix M, the bias h
/// and the task acceleration at zero input `drift` (J_dot v, or its closed-loop version).
DynamicManipulability dynamic_ellipsoid(const Eigen::MatrixXd& J, const Eigen::MatrixXd& M, const Eigen::VectorXd& h,
                                        const Eigen::VectorXd& drift, double rank_tol = 1e-10,
                                        const char* fn = "dynamic_ellipsoid");
/// Dynamic manipulability of a frame at (q, v) (v = 0: gravity shift only).
DynamicManipulability dynamic_manipulability(const Model& model, Data& data, const Eigen::VectorXd& q,
                                             const Eigen::VectorXd& v, int frame, const Task& task = Task(),
                                             double rank_tol = 1e-10);

/// Gradient dmeasure/dq (size nv; configurations of 1-DOF joints) of a kinematic measure of a frame's
/// task Jacobian: dJ/dq_k by forward-mode autodiff (Dual) of the Jacobian, then the first-order
/// perturbation of the singular values, ds_i = u_i^T dJ v_i (exact for distinct singular values).
Eigen::VectorXd manipulability_gradient(const Model& model, const Eigen::VectorXd& q, int frame,
                                        ManipulabilityKind kind = ManipulabilityKind::Yoshikawa,
                                        const Task& task = Task());

/// Second moment Sigma = E[x x^T] of a direction density on the unit sphere of R^m (m = 2 or 3)
/// by adaptive quadrature (trapezoid rule in angle for m = 2; Gauss-Legendre in cos(theta) x
/// trapezoid in phi for m = 3), refined until two successive estimates differ by less than tol
/// relative. `density` need not be normalised. `error` receives the last difference.
Eigen::MatrixXd direction_second_moment(int m, const std::function<double(const Eigen::VectorXd&)>& density,
                                        double tol = 1e-6, double* error = nullptr);

/// The seed's deviation family (our definition, its text being lost): x = (u + g e)/|u + g e|
/// with u uniform on the sphere, e the nominal task direction and g >= 0 the deviation magnitude
/// (g = 0: uniform; g -> inf: always e). Its second moment, by the same quadrature.
Eigen::MatrixXd deviation_second_moment(const Eigen::VectorXd& direction, double g, double tol = 1e-6,
                                        double* error = nullptr);

/// E_P[f(x)]: the expectation of f over unit task directions x (m = 2 or 3) with density P (empty:
/// uniform), by the same adaptive quadrature, refined until two levels agree to tol relative to
/// max(|E|, scale) (scale > 0 for integrals that may vanish, such as derivatives).
double direction_expectation(int m, const std::function<double(const Eigen::VectorXd&)>& density,
                             const std::function<double(const Eigen::VectorXd&)>& f, double tol = 1e-6,
                             double* error = nullptr, double scale = 0.0);

/// Stochastic manipulability: E_P[r(x)], the expected radius r(x) of the manipulability ellipsoid
/// along a random unit task direction x with density P (None / empty: uniform), where
/// r(x) = 1 / sqrt(x^T (J J^T)^+ x) inside the range of J and 0 for directions it cannot reach.
/// For a 2 x n Jacobian and the uniform density, E = s_1 s_2 / AGM(s_1, s_2) (arithmetic-geometric
/// mean). Quadrature as direction_second_moment (m = 2, 3).
double stochastic_manipulability(const Eigen::MatrixXd& J,
                                 const std::function<double(const Eigen::VectorXd&)>& density = nullptr,
                                 double tol = 1e-6, double rank_tol = 1e-10, double* error = nullptr);

/// Stochastic dynamic manipulability: E_P[t(x)], where t(x) >= 0 is the largest task acceleration
/// along x that unit torques reach from the shifted dynamic ellipsoid {b + J M^-1 tau : |tau| <= 1}
/// (0 where the shift b, gravity and velocity terms, makes x unreachable).
double stochastic_dynamic_manipulability(const DynamicManipulability& dm,
                                         const std::function<double(const Eigen::VectorXd&)>& density = nullptr,
                                         double tol = 1e-6, double rank_tol = 1e-10, double* error = nullptr);

/// E_s = trace((I - J J^+) Sigma) (Sigma = I/m when empty: the uniform density). With damping
/// lambda > 0 the damped least-squares inverse J^T (J J^T + lambda^2 I)^-1 replaces J^+ (resolved
/// rate control near singularities): J J^+ = U diag(s_i^2 / (s_i^2 + lambda^2)) U^T, and E_s
/// rises smoothly as the arm approaches a singularity instead of jumping to (m - r)/m at it.
double stochastic_singularity_measure(const Eigen::MatrixXd& J, const Eigen::MatrixXd& Sigma = Eigen::MatrixXd(),
                                      double rank_tol = 1e-10, double damping = 0.0);

/// Gradients dmeasure/dq (1-DOF joints) of the dynamic and stochastic measures of a frame: forward-mode
/// autodiff (Dual) of J, M, h and J_dot v along each joint, then the measure's formula in Dual
/// arithmetic with Cholesky solves (the stochastic ones through the same quadrature). Where a measure
/// is not differentiable (0 at a singularity; E_s without damping, which is piecewise constant) the
/// gradient returned is 0.
Eigen::VectorXd dynamic_manipulability_gradient(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                int frame, const Task& task = Task());
Eigen::VectorXd stochastic_singularity_measure_gradient(const Model& model, const Eigen::VectorXd& q, int frame,
                                                        const Task& task = Task(),
                                                        const Eigen::MatrixXd& Sigma = Eigen::MatrixXd(),
                                                        double damping = 0.0);
Eigen::VectorXd stochastic_manipulability_gradient(const Model& model, const Eigen::VectorXd& q, int frame,
                                                   const Task& task = Task(),
                                                   const std::function<double(const Eigen::VectorXd&)>& density = nullptr,
                                                   double tol = 1e-6);
Eigen::VectorXd stochastic_dynamic_manipulability_gradient(
    const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v, int frame, const Task& task = Task(),
    const std::function<double(const Eigen::VectorXd&)>& density = nullptr, double tol = 1e-6);

}  // namespace flexdyn
