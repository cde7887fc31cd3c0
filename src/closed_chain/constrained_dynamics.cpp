// Constrained forward dynamics and inverse dynamics of rigid loops (closed_chain/constrained_dynamics.hpp).
#include "flexdyn/closed_chain/constrained_dynamics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/rnea.hpp"
#include "loop_solvers.hpp"

namespace flexdyn {

using detail::columns;
using detail::psd_pinv_solve;

const Eigen::VectorXd& constrained_forward_dynamics(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q,
                                                    const Eigen::VectorXd& v, const Eigen::VectorXd& tau,
                                                    const LoopOptions& opt) {
  detail::check_loop_configuration(m, q, "constrained_forward_dynamics");
  if (v.size() != m.nv() || tau.size() != m.nv())
    throw ArgumentError("constrained_forward_dynamics: v and tau must have size " + std::to_string(m.nv()));
  const Eigen::MatrixXd M = crba(m.tree, d.tree, q);
  const Eigen::VectorXd h = nonlinear_effects(m.tree, d.tree, q, v);
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  const Eigen::VectorXd a0 = llt.solve(tau - h - m.rotor_damping.cwiseProduct(v));
  d.rank = 0;
  d.lambda.setZero(m.nc());
  if (m.nc() == 0) {
    d.ddq = a0;
    return d.ddq;
  }
  Eigen::MatrixXd J;
  const Eigen::VectorXd phi = loop_residual(m, d, q, &J);
  Eigen::VectorXd rhs = -loop_bias_acceleration(m, d, q, v) - J * a0;
  if (opt.baumgarte_alpha != 0) rhs -= 2 * opt.baumgarte_alpha * (J * v);
  if (opt.baumgarte_beta != 0) rhs -= opt.baumgarte_beta * opt.baumgarte_beta * phi;
  const Eigen::MatrixXd MinvJt = llt.solve(J.transpose());
  d.rank = psd_pinv_solve(J * MinvJt, rhs, opt.rank_tolerance, d.lambda);
  d.ddq = a0 + MinvJt * d.lambda;
  return d.ddq;
}

const Eigen::VectorXd& loop_inverse_dynamics(const RigidLoopModel& m, RigidLoopData& d, const Eigen::VectorXd& q_guess,
                                             const Eigen::VectorXd& q_a, const Eigen::VectorXd& v_a,
                                             const Eigen::VectorXd& a_a, const LoopOptions& opt) {
  const auto na = static_cast<Eigen::Index>(m.actuated.size());
  if (q_a.size() != na || v_a.size() != na || a_a.size() != na)
    throw ArgumentError("loop_inverse_dynamics: q_a, v_a and a_a must have one entry per actuated joint (" +
                        std::to_string(na) + ")");
  detail::check_loop_configuration(m, q_guess, "loop_inverse_dynamics");
  Eigen::VectorXd q0 = q_guess;
  for (Eigen::Index k = 0; k < na; ++k) q0[m.actuated[k]] = q_a[k];
  d.q = assemble(m, d, q0, opt).q;
  d.v = assemble_velocity(m, d, d.q, v_a, opt);
  d.ddq = assemble_acceleration(m, d, d.q, d.v, a_a, opt);
  const Eigen::VectorXd tau = rnea(m.tree, d.tree, d.q, d.v, d.ddq) + m.rotor_damping.cwiseProduct(d.v);
  const Eigen::MatrixXd& J = loop_jacobian(m, d, d.q);
  // passive rows: 0 = tau_p - J_p^T lambda; actuated rows: u = tau_a - J_a^T lambda
  const Eigen::MatrixXd Jp = columns(J, m.passive);
  Eigen::VectorXd tau_p(static_cast<Eigen::Index>(m.passive.size()));
  for (std::size_t k = 0; k < m.passive.size(); ++k) tau_p[static_cast<Eigen::Index>(k)] = tau[m.passive[k]];
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Jp.transpose());
  cod.setThreshold(opt.rank_tolerance);
  d.lambda = cod.solve(tau_p);
  const Eigen::VectorXd JtL = J.transpose() * d.lambda;
  d.u.resize(na);
  for (Eigen::Index k = 0; k < na; ++k) d.u[k] = tau[m.actuated[k]] - JtL[m.actuated[k]];
  return d.u;
}

}  // namespace flexdyn
