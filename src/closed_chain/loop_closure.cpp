// Rigid loops: constraints, assembly, velocity maps, projection and energy (closed_chain/loop_closure.hpp).
#include "flexdyn/closed_chain/loop_closure.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <sstream>

#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/jacobian.hpp"
#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/algorithm/rnea.hpp"
#include "loop_solvers.hpp"

namespace flexdyn {
namespace detail {

void check_loop_configuration(const RigidLoopModel& m, const Eigen::VectorXd& q, const char* fn) {
  if (q.size() != m.tree.nq)
    throw ArgumentError(std::string(fn) + ": q has size " + std::to_string(q.size()) + ", expected " +
                        std::to_string(m.tree.nq));
  if (!q.allFinite()) throw ArgumentError(std::string(fn) + ": q has non-finite entries");
}

Eigen::MatrixXd columns(const Eigen::MatrixXd& J, const std::vector<int>& cols) {
  Eigen::MatrixXd r(J.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t k = 0; k < cols.size(); ++k) r.col(static_cast<Eigen::Index>(k)) = J.col(cols[k]);
  return r;
}

}  // namespace detail

namespace {

using detail::columns;
using detail::psd_pinv_solve;

template <typename S>
void evaluate_loops(const RigidLoopModel& m, const ModelTpl<S>& tree, DataTpl<S>& d, const VectorX<S>& q,
                    VectorX<S>& phi, MatrixX<S>* J_out) {
  compute_joint_jacobians(tree, d, q);
  phi.resize(m.nc());
  Matrix6X<S> Ja(6, tree.nv), Jb(6, tree.nv);
  if (J_out) J_out->resize(m.nc(), tree.nv);
  for (std::size_t l = 0; l < m.loops.size(); ++l) {
    const LoopClosure& lc = m.loops[l];
    const SE3Tpl<S> A = update_frame_placement(tree, d, lc.frame_a);
    const SE3Tpl<S> B = update_frame_placement(tree, d, lc.frame_b);
    const Vector3<S> e1 = A.R * lc.u1.template cast<S>(), e2 = A.R * lc.u2.template cast<S>();
    const Vector3<S> zb = B.R * lc.axis.template cast<S>();
    const int r = 5 * static_cast<int>(l);
    phi.template segment<3>(r) = B.p - A.p;
    phi[r + 3] = e1.dot(zb);
    phi[r + 4] = e2.dot(zb);
    if (!J_out) continue;
    frame_jacobian(tree, d, lc.frame_a, ReferenceFrame::LocalWorldAligned, Ja);
    frame_jacobian(tree, d, lc.frame_b, ReferenceFrame::LocalWorldAligned, Jb);
    const Matrix6X<S> dJ = Jb - Ja;
    J_out->template middleRows<3>(r) = dJ.template topRows<3>();
    J_out->row(r + 3) = zb.cross(e1).transpose() * dJ.template bottomRows<3>();
    J_out->row(r + 4) = zb.cross(e2).transpose() * dJ.template bottomRows<3>();
  }
}

std::string worst_loop(const RigidLoopModel& m, const Eigen::VectorXd& phi) {
  int worst = 0;
  double w = -1;
  for (std::size_t l = 0; l < m.loops.size(); ++l) {
    const double e = phi.segment<5>(5 * static_cast<Eigen::Index>(l)).cwiseAbs().maxCoeff();
    if (e > w) {
      w = e;
      worst = static_cast<int>(l);
    }
  }
  std::ostringstream os;
  os << "loop joint '" << m.loops[static_cast<std::size_t>(worst)].name << "' (residual " << w << ")";
  return os.str();
}

/// Solves J_p x_p = rhs for the passive coordinates (least squares, complete orthogonal

Eigen::MatrixXd solve_passive(const RigidLoopModel& m, const Eigen::MatrixXd& J, const Eigen::MatrixXd& rhs,
                              const LoopOptions& opt, const char* what) {
  const Eigen::MatrixXd Jp = columns(J, m.passive);
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Jp);
  cod.setThreshold(opt.rank_tolerance);
  if (cod.rank() < Jp.cols()) {
    std::ostringstream os;
    os << what << ": singular configuration: the constraints determine only " << cod.rank() << " of the "
       << Jp.cols() << " passive joint rates (the mechanism is at a singularity or under-constrained)";
    throw LoopClosureError(os.str());
  }
  return cod.solve(rhs);
}

}  // namespace

Eigen::VectorXd loop_residual(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q, Eigen::MatrixXd* J) {
  detail::check_loop_configuration(m, q, "loop_residual");
  Eigen::VectorXd phi;
  evaluate_loops<double>(m, m.tree, d.tree, q, phi, J);
  return phi;
}

const Eigen::MatrixXd& loop_jacobian(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q) {
  loop_residual(m, d, q, &d.J);
  return d.J;
}

Eigen::VectorXd loop_bias_acceleration(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& v) {
  detail::check_loop_configuration(m, q, "loop_bias_acceleration");
  // d/dt (J(q) v) at fixed v is the derivative along q_dot = v (revolute trees: nq == nv)
  VectorX<Dual> qd(q.size());
  for (Eigen::Index k = 0; k < q.size(); ++k) qd[k] = Dual(q[k], v[k]);
  VectorX<Dual> phi;
  MatrixX<Dual> J;
  evaluate_loops<Dual>(m, m.tree_dual, d.tree_dual, qd, phi, &J);
  const VectorX<Dual> Jv = J * v.cast<Dual>();
  Eigen::VectorXd r(Jv.size());
  for (Eigen::Index k = 0; k < Jv.size(); ++k) r[k] = Jv[k].deriv();
  return r;
}

Eigen::MatrixXd loop_jacobian_derivative(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                         const Eigen::VectorXd& dq) {
  detail::check_loop_configuration(m, q, "loop_jacobian_derivative");
  if (dq.size() != m.nv()) throw ArgumentError("loop_jacobian_derivative: dq must have size " + std::to_string(m.nv()));
  VectorX<Dual> qd(q.size());
  for (Eigen::Index k = 0; k < q.size(); ++k) qd[k] = Dual(q[k], dq[k]);
  VectorX<Dual> phi;
  MatrixX<Dual> J;
  evaluate_loops<Dual>(m, m.tree_dual, d.tree_dual, qd, phi, &J);
  Eigen::MatrixXd dJ(J.rows(), J.cols());
  for (Eigen::Index r = 0; r < J.rows(); ++r)
    for (Eigen::Index c = 0; c < J.cols(); ++c) dJ(r, c) = J(r, c).deriv();
  return dJ;
}

AssemblyResult assemble(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q_guess, const LoopOptions& opt) {
  detail::check_loop_configuration(m, q_guess, "assemble");
  AssemblyResult res;
  res.q = q_guess;
  Eigen::MatrixXd J;
  Eigen::VectorXd phi = loop_residual(m, d, res.q, &J);
  double mu = 1e-6;
  const int np = static_cast<int>(m.passive.size());
  for (res.iterations = 0; res.iterations < opt.max_iterations; ++res.iterations) {
    res.residual = phi.size() ? phi.cwiseAbs().maxCoeff() : 0.0;
    if (res.residual <= opt.tolerance) return res;
    // Levenberg-Marquardt step on the passive coordinates
    const Eigen::MatrixXd Jp = columns(J, m.passive);
    const Eigen::MatrixXd H = Jp.transpose() * Jp;
    const Eigen::VectorXd g = Jp.transpose() * phi;
    bool accepted = false;
    for (int tries = 0; tries < 30 && !accepted; ++tries) {
      const Eigen::MatrixXd A = H + mu * (Eigen::MatrixXd::Identity(np, np) * (1.0 + H.diagonal().maxCoeff()));
      const Eigen::VectorXd step = -A.ldlt().solve(g);
      Eigen::VectorXd q_new = res.q;
      for (int k = 0; k < np; ++k) q_new[m.passive[k]] += step[k];
      Eigen::MatrixXd J_new;
      const Eigen::VectorXd phi_new = loop_residual(m, d, q_new, &J_new);
      if (phi_new.squaredNorm() < phi.squaredNorm()) {
        res.q = q_new;
        phi = phi_new;
        J = J_new;
        mu = std::max(mu / 10, 1e-15);
        accepted = true;
      } else {
        mu *= 10;
      }
    }
    if (!accepted) break;  // stuck in a minimum of |phi| that is not zero
  }
  res.residual = phi.size() ? phi.cwiseAbs().maxCoeff() : 0.0;
  if (res.residual <= opt.tolerance) return res;
  std::ostringstream os;
  os << "assemble: the loops cannot close for the given actuated joints: " << worst_loop(m, phi) << " after "
     << res.iterations << " iterations";
  throw LoopClosureError(os.str());
}

Eigen::VectorXd assemble_velocity(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                  const Eigen::VectorXd& v_actuated, const LoopOptions& opt) {
  if (v_actuated.size() != static_cast<Eigen::Index>(m.actuated.size()))
    throw ArgumentError("assemble_velocity: expected " + std::to_string(m.actuated.size()) + " actuated rates");
  const Eigen::MatrixXd& J = loop_jacobian(m, d, q);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv());
  for (std::size_t k = 0; k < m.actuated.size(); ++k) v[m.actuated[k]] = v_actuated[static_cast<Eigen::Index>(k)];
  const Eigen::VectorXd vp = solve_passive(m, J, -(J * v), opt, "assemble_velocity");
  for (std::size_t k = 0; k < m.passive.size(); ++k) v[m.passive[k]] = vp[static_cast<Eigen::Index>(k)];
  return v;
}

Eigen::MatrixXd loop_velocity_map(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                  const LoopOptions& opt) {
  const Eigen::MatrixXd& J = loop_jacobian(m, d, q);
  const auto na = static_cast<Eigen::Index>(m.actuated.size());
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m.nv(), na);
  for (Eigen::Index k = 0; k < na; ++k) G(m.actuated[static_cast<std::size_t>(k)], k) = 1.0;
  const Eigen::MatrixXd Gp = solve_passive(m, J, -(J * G), opt, "loop_velocity_map");  // J_p G_p = -J_a
  for (std::size_t k = 0; k < m.passive.size(); ++k) G.row(m.passive[k]) = Gp.row(static_cast<Eigen::Index>(k));
  return G;
}

std::vector<Eigen::MatrixXd> loop_velocity_map_derivatives(const RigidLoopModel& m, RigidLoopData& d,
                                                           const Eigen::VectorXd& q, const Eigen::MatrixXd& G,
                                                           const LoopOptions& opt) {
  const Eigen::Index na = G.cols();
  Eigen::MatrixXd rhs;  // [-(dJ.dq_0) G, -(dJ.dq_1) G, ...]
  for (Eigen::Index k = 0; k < na; ++k) {
    const Eigen::MatrixXd dJG = loop_jacobian_derivative(m, d, q, G.col(k)) * G;
    if (k == 0) rhs.resize(dJG.rows(), na * na);
    rhs.middleCols(k * na, na) = -dJG;
  }
  const Eigen::MatrixXd dGp = solve_passive(m, loop_jacobian(m, d, q), rhs, opt, "loop_velocity_map_derivatives");
  std::vector<Eigen::MatrixXd> dG(static_cast<std::size_t>(na), Eigen::MatrixXd::Zero(G.rows(), na));
  for (Eigen::Index k = 0; k < na; ++k)
    for (std::size_t p = 0; p < m.passive.size(); ++p)
      dG[static_cast<std::size_t>(k)].row(m.passive[p]) = dGp.block(static_cast<Eigen::Index>(p), k * na, 1, na);
  return dG;
}

Eigen::VectorXd assemble_acceleration(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                      const Eigen::VectorXd& v, const Eigen::VectorXd& a_actuated,
                                      const LoopOptions& opt) {
  if (a_actuated.size() != static_cast<Eigen::Index>(m.actuated.size()))
    throw ArgumentError("assemble_acceleration: expected " + std::to_string(m.actuated.size()) +
                        " actuated accelerations");
  const Eigen::VectorXd bias = loop_bias_acceleration(m, d, q, v);
  const Eigen::MatrixXd& J = loop_jacobian(m, d, q);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(m.nv());
  for (std::size_t k = 0; k < m.actuated.size(); ++k) a[m.actuated[k]] = a_actuated[static_cast<Eigen::Index>(k)];
  const Eigen::VectorXd ap = solve_passive(m, J, -bias - J * a, opt, "assemble_acceleration");
  for (std::size_t k = 0; k < m.passive.size(); ++k) a[m.passive[k]] = ap[static_cast<Eigen::Index>(k)];
  return a;
}

int project_to_constraints(const RigidLoopModel& m, RigidLoopData& d, Eigen::VectorXd& q, Eigen::VectorXd& v,
                           const LoopOptions& opt) {
  detail::check_loop_configuration(m, q, "project_to_constraints");
  if (m.nc() == 0) return 0;
  const Eigen::MatrixXd M = crba(m.tree, d.tree, q);
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  Eigen::MatrixXd J;
  Eigen::VectorXd phi = loop_residual(m, d, q, &J);
  Eigen::VectorXd mu;
  int it = 0;
  for (; phi.cwiseAbs().maxCoeff() > opt.tolerance; ++it) {
    if (it >= opt.max_iterations)
      throw LoopClosureError("project_to_constraints: no convergence onto the constraints: " + worst_loop(m, phi));
    const Eigen::MatrixXd MinvJt = llt.solve(J.transpose());
    psd_pinv_solve(J * MinvJt, phi, opt.rank_tolerance, mu);
    q -= MinvJt * mu;
    phi = loop_residual(m, d, q, &J);
  }
  const Eigen::MatrixXd MinvJt = llt.solve(J.transpose());
  psd_pinv_solve(J * MinvJt, J * v, opt.rank_tolerance, mu);
  v -= MinvJt * mu;
  return it;
}

double loop_energy(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const Eigen::MatrixXd M = crba(m.tree, d.tree, q);
  double E = 0.5 * v.dot(M * v);
  forward_kinematics(m.tree, d.tree, q);
  for (int i = 1; i <= m.graph.nlinks(); ++i) {
    const SE3& X = update_frame_placement(m.tree, d.tree, m.com_frame[i]);
    E -= m.graph.links[i].mass * m.graph.gravity.dot(X.p);
  }
  return E;
}

ClosedLinkState undeformed_closed_link_state(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& v) {
  detail::check_loop_configuration(m, q, "undeformed_closed_link_state");
  if (v.size() != m.nv()) throw ArgumentError("undeformed_closed_link_state: v must have size " + std::to_string(m.nv()));
  const ClosedLinkModel& g = m.graph;
  ClosedLinkState x(g);
  compute_joint_jacobians(m.tree, d.tree, q);
  for (int i = 1; i <= g.nlinks(); ++i) {
    const SE3& X = update_frame_placement(m.tree, d.tree, m.com_frame[i]);
    frame_jacobian(m.tree, d.tree, m.com_frame[i], ReferenceFrame::LocalWorldAligned, d.Jframe);
    const Vector6<double> tw = d.Jframe * v;
    x.r[i] = X.p;
    x.R[i] = X.R;
    x.v[i] = tw.head<3>();
    x.w[i] = X.R.transpose() * tw.tail<3>();
  }
  // joint angles from the relative rotation of the two joint frames (loop joints too)
  for (int j = 0; j < g.njoints(); ++j) {
    const int k = g.rotor[j];
    if (k < 0) continue;
    const int dof = m.dof(j);
    const double N = g.joints[j].params.gear_ratio;
    x.theta[k] = N * q[dof];
    x.theta_dot[k] = N * v[dof];
  }
  return x;
}


}  // namespace flexdyn
