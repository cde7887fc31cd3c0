// Measures of parallel-driven mechanisms (analysis/closed_chain_manipulability.hpp).
#include "flexdyn/analysis/closed_chain_manipulability.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/rnea.hpp"

namespace flexdyn {

namespace {

void check_frame(const RigidLoopModel& m, int frame, const char* fn) {
  if (frame < 0 || frame >= m.tree.nframes())
    throw ArgumentError(std::string(fn) + ": frame index " + std::to_string(frame) + " out of range");
  if (m.actuated.empty()) throw ArgumentError(std::string(fn) + ": the mechanism has no actuated joints");
}


/// Task coordinates of the frame's position (the task's translational rows; the rotational rows of
/// a planar arm are taken as the angle about that axis, which has no global coordinate: they are
/// held by the Jacobian step only).
Eigen::VectorXd task_position(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q, int frame,
                              const Task& task) {
  forward_kinematics(m.tree, d.tree, q);
  const Eigen::Vector3d p = update_frame_placement(m.tree, d.tree, frame).p;
  Matrix6X<double> P = Matrix6X<double>::Zero(6, 1);
  P.col(0).head<3>() = p;
  return task_rows(P, task).col(0);
}

double measure_at(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q, int frame, const Task& task,
                  const RedundancyOptions& opt) {
  if (opt.dynamic)
    return dynamic_manipulability(m, d, q, Eigen::VectorXd::Zero(m.nv()), frame, task).measure;
  return manipulability(task_jacobian(m, d, q, frame, task), opt.kind);
}

/// The assembled configuration with actuated coordinates q_a (passive ones from the branch of q).
Eigen::VectorXd with_actuated(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q, const Eigen::VectorXd& qa) {
  Eigen::VectorXd g = q;
  for (std::size_t k = 0; k < m.actuated.size(); ++k) g[m.actuated[k]] = qa[static_cast<Eigen::Index>(k)];
  return assemble(m, d, g).q;
}

Eigen::VectorXd actuated_of(const RigidLoopModel& m, const Eigen::VectorXd& q) {
  Eigen::VectorXd qa(static_cast<Eigen::Index>(m.actuated.size()));
  for (std::size_t k = 0; k < m.actuated.size(); ++k) qa[static_cast<Eigen::Index>(k)] = q[m.actuated[k]];
  return qa;
}

}  // namespace

Eigen::MatrixXd task_jacobian(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q, int frame,
                                       const Task& task) {
  check_frame(m, frame, "task_jacobian");
  const Eigen::MatrixXd G = loop_velocity_map(m, d, q);
  return task_jacobian(m.tree, d.tree, q, frame, task) * G;
}

DynamicManipulability dynamic_manipulability(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                                      const Eigen::VectorXd& v, int frame, const Task& task,
                                                      double rank_tol) {
  check_frame(m, frame, "dynamic_manipulability");
  if (v.size() != m.nv())
    throw ArgumentError("dynamic_manipulability: v must have size " + std::to_string(m.nv()));
  const Eigen::MatrixXd G = loop_velocity_map(m, d, q);
  const Eigen::MatrixXd J = task_jacobian(m.tree, d.tree, q, frame, task);
  const Eigen::MatrixXd Ja = J * G;
  const Eigen::MatrixXd M = crba(m.tree, d.tree, q);
  // bias forces with the rotors' damping (their reflected inertia is in M: the tree's armature)
  const Eigen::VectorXd h = nonlinear_effects(m.tree, d.tree, q, v) + m.rotor_damping.cwiseProduct(v);
  const Eigen::VectorXd gv =
      assemble_acceleration(m, d, q, v, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.actuated.size())));
  Matrix6X<double> a6(6, 1);
  a6.col(0) = frame_classical_acceleration(m.tree, d.tree, q, v, gv, frame);  // J g_v + J_dot v
  // actuator space: M_a = G^T M G, h_a = G^T (h + M g_v)
  return dynamic_ellipsoid(Ja, G.transpose() * M * G, G.transpose() * (h + M * gv), task_rows(a6, task).col(0),
                           rank_tol, "dynamic_manipulability");
}

Eigen::VectorXd manipulability_gradient(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                                 int frame, ManipulabilityKind kind, const Task& task) {
  check_frame(m, frame, "manipulability_gradient");
  const Eigen::MatrixXd G = loop_velocity_map(m, d, q);
  const Eigen::MatrixXd J = task_jacobian(m.tree, d.tree, q, frame, task);
  const Eigen::MatrixXd Ja = J * G;
  if (Ja.rows() > Ja.cols())
    throw ArgumentError("manipulability_gradient: more task rows than actuated joints: every measure is 0");
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ja, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  const std::vector<Eigen::MatrixXd> dG = loop_velocity_map_derivatives(m, d, q, G);
  const auto na = static_cast<Eigen::Index>(m.actuated.size());
  Eigen::VectorXd grad(na);
  for (Eigen::Index k = 0; k < na; ++k) {  // along the loop-consistent motion G e_k of motor k
    const Eigen::MatrixXd dJa = task_jacobian_derivative(m.tree_dual, d.tree_dual, q, G.col(k), frame, task) * G +
                                J * dG[static_cast<std::size_t>(k)];  // dJ_a = dJ G + J dG
    grad[k] = measure_derivative(svd, s, dJa, kind);
  }
  return grad;
}

RedundancyOptimum optimize_redundant_configuration(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q0,
                                                   int frame, const Task& task, const RedundancyOptions& opt) {
  check_frame(m, frame, "optimize_redundant_configuration");
  RedundancyOptimum r;
  r.q = assemble(m, d, q0).q;
  const Eigen::VectorXd x0 = task_position(m, d, r.q, frame, task);
  const auto na = static_cast<Eigen::Index>(m.actuated.size());
  const Eigen::MatrixXd J0 = task_jacobian(m, d, r.q, frame, task);
  if (J0.rows() >= na)
    throw ArgumentError("optimize_redundant_configuration: the mechanism is not redundant for this task (" +
                        std::to_string(na) + " actuated joints, " + std::to_string(J0.rows()) + " task rows)");
  r.measure = r.initial_measure = measure_at(m, d, r.q, frame, task, opt);
  double step = opt.initial_step;
  for (r.iterations = 0; r.iterations < opt.max_iterations; ++r.iterations) {
    // projected gradient along the self-motion
    const Eigen::VectorXd qa = actuated_of(m, r.q);
    Eigen::VectorXd grad(na);
    if (!opt.dynamic) {
      grad = manipulability_gradient(m, d, r.q, frame, opt.kind, task);
    } else {
      for (Eigen::Index k = 0; k < na; ++k) {
        const double h = 1e-6;
        Eigen::VectorXd p = qa, n = qa;
        p[k] += h;
        n[k] -= h;
        grad[k] = (measure_at(m, d, with_actuated(m, d, r.q, p), frame, task, opt) -
                   measure_at(m, d, with_actuated(m, d, r.q, n), frame, task, opt)) /
                  (2 * h);
      }
    }
    const Eigen::MatrixXd Ja = task_jacobian(m, d, r.q, frame, task);
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Ja);
    const Eigen::VectorXd g_null = grad - cod.pseudoInverse() * (Ja * grad);
    r.projected_gradient = g_null.norm();
    if (r.projected_gradient < opt.tolerance) break;
    // line search along the projected gradient, with Newton corrections back onto the task point
    bool accepted = false;
    for (int tries = 0; tries < 20 && !accepted; ++tries) {
      Eigen::VectorXd qa_new = qa + step * g_null / r.projected_gradient;
      Eigen::VectorXd q_new;
      bool on_task = true;
      try {
        q_new = with_actuated(m, d, r.q, qa_new);
        for (int c = 0; c < 20; ++c) {
          const Eigen::VectorXd e = x0 - task_position(m, d, q_new, frame, task);
          if (e.norm() < opt.position_tolerance) break;
          const Eigen::MatrixXd Jc = task_jacobian(m, d, q_new, frame, task);
          qa_new += Jc.completeOrthogonalDecomposition().solve(e);
          q_new = with_actuated(m, d, q_new, qa_new);
        }
        on_task = (x0 - task_position(m, d, q_new, frame, task)).norm() <= 1e3 * opt.position_tolerance;
      } catch (const LoopClosureError&) {
        on_task = false;  // the step left the workspace or met a singularity
      }
      const double w = on_task ? measure_at(m, d, q_new, frame, task, opt) : -1.0;
      if (on_task && w > r.measure) {
        r.q = q_new;
        r.measure = w;
        r.history.push_back(w);
        accepted = true;
        step = std::min(2 * step, 4 * opt.initial_step);
      } else {
        step *= 0.5;
      }
    }
    if (!accepted) break;  // no ascent along the self-motion at any step length: a maximum
  }
  return r;
}

}  // namespace flexdyn
