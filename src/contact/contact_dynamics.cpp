// Rigid contact dynamics and the impact map (contact/contact_dynamics.hpp). One RNEA pass gives the
// bias forces h and, with the world placements, the contact rows' drift; CRBA gives M, factored
// without fill-in along the tree (numerics/tree_ltdl.hpp); the Delassus matrix J M^-1 Jf^T is
// factored by Cholesky when its pivots show full rank, else solved by pseudo-inverse.
#include "flexdyn/contact/contact_dynamics.hpp"

#include <vector>

#include <Eigen/Cholesky>

#include "contact_rows.hpp"
#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/algorithm/rnea.hpp"
#include "../numerics/psd_solve.hpp"
#include "../numerics/tree_ltdl.hpp"

namespace flexdyn {

namespace {

void check_sized(const Eigen::VectorXd& x, int n, const char* what, const char* fn) {
  if (x.size() != n)
    throw ArgumentError(std::string(fn) + ": " + what + " has size " + std::to_string(x.size()) + ", expected " +
                        std::to_string(n));
  if (!x.allFinite()) throw ArgumentError(std::string(fn) + ": " + what + " has non-finite entries");
}

/// After RNEA's forward pass (liMi, v, a_gf with gravity): oMi, and a = a_gf minus the uniform
/// gravity field seen in each joint frame (the accelerations at zero joint acceleration).
void placements_and_drift(const Model& model, Data& d) {
  const Eigen::Vector3d g = model.gravity.head<3>();
  d.oMi[0] = SE3();
  for (int i = 1; i < model.njoints; ++i) {
    const auto is = static_cast<std::size_t>(i);
    d.oMi[is] = d.oMi[static_cast<std::size_t>(model.parents[is])] * d.liMi[is];
    d.a[is] = d.a_gf[is];
    d.a[is].head<3>() += d.oMi[is].R.transpose() * g;
  }
}

/// M = crba(q) factored along the tree into cd.LD; ModelError when M is not positive definite.
void factor_inertia(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q, const char* fn) {
  cd.M = crba(m.robot, cd.robot, q);
  cd.LD = cd.M;
  if (!detail::tree_ltdl(cd.LD, m.dof_parent))
    throw ModelError(std::string(fn) + ": the joint-space inertia of '" + m.robot.name +
                     "' is not positive definite at this configuration (a massless chain end?)");
}

/// cd.MinvJft = M^-1 Jf^T (the velocity change per unit row force).
void inverse_inertia_times_forces(const ContactModel& m, ContactData& cd) {
  cd.MinvJft = cd.Jf.transpose();
  detail::tree_ltdl_solve(cd.LD, m.dof_parent, cd.MinvJft);
}

/// The same with the dofs L = m.impact_locked_dofs held (an impact's velocity change): M_ff^-1 Jf_f^T
/// on the free dofs f, zero on L; the impulses that hold L are internal and drop out.
void inverse_inertia_times_forces_locked(const ContactModel& m, ContactData& cd) {
  const std::vector<int>& L = m.impact_locked_dofs;
  std::vector<int> free;
  for (int i = 0, l = 0; i < m.nv(); ++i) {
    if (l < static_cast<int>(L.size()) && L[static_cast<std::size_t>(l)] == i) {
      ++l;
      continue;
    }
    free.push_back(i);
  }
  const auto nf = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd Mff(nf, nf), Jft(nf, cd.Jf.rows());
  for (Eigen::Index a = 0; a < nf; ++a) {
    Jft.row(a) = cd.Jf.col(free[static_cast<std::size_t>(a)]).transpose();
    for (Eigen::Index b = 0; b < nf; ++b)
      Mff(a, b) = cd.M(free[static_cast<std::size_t>(a)], free[static_cast<std::size_t>(b)]);
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(Mff);  // a principal block of an SPD matrix: SPD
  const Eigen::MatrixXd x = ldlt.solve(Jft);
  cd.MinvJft.setZero(m.nv(), cd.Jf.rows());
  for (Eigen::Index a = 0; a < nf; ++a) cd.MinvJft.row(free[static_cast<std::size_t>(a)]) = x.row(a);
}

/// J (cd.MinvJft) lambda = rhs; returns the rank.
template <class Rhs>
int delassus_solve(ContactData& cd, const Rhs& rhs, double tol, Rhs& lambda) {
  cd.G.noalias() = cd.J * cd.MinvJft;
  if (cd.J != cd.Jf) return detail::pinv_solve(cd.G, rhs, tol, lambda);
  // full rank: Cholesky, accepted when its smallest pivot clears the threshold
  const Eigen::LLT<Eigen::MatrixXd> llt(cd.G);
  if (llt.info() == Eigen::Success) {
    const Eigen::VectorXd piv = llt.matrixLLT().diagonal().cwiseAbs2();
    if (piv.minCoeff() > tol * cd.G.diagonal().maxCoeff()) {
      lambda = llt.solve(rhs);
      return static_cast<int>(cd.G.rows());
    }
  }
  return detail::psd_pinv_solve(cd.G, rhs, tol, lambda);
}

/// Per contact: its normal and tangential force (or impulse) from the rows' lambda.
void split_forces(const ContactModel& m, ContactData& cd, const std::vector<ContactMode>& modes) {
  cd.normal_force.setZero();
  cd.tangential_force.setZero();
  for (int k = 0; k < m.ncontacts(); ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const int r = cd.first_row[ks];
    if (r < 0) continue;
    const Contact& c = m.contacts[ks];
    if (c.type == ContactType::Flat) {  // the wrench's force in the contact frame, to the plane's basis
      const SE3 oMc = cd.robot.oMi[m.joint[ks]] * m.joint_placement[ks];
      const Eigen::Vector3d f = m.basis[ks].transpose() * (oMc.R * cd.lambda.segment<3>(r));
      cd.normal_force[k] = f[2];
      cd.tangential_force.row(k) = f.head<2>().transpose();
    } else if (modes[ks] == ContactMode::Stick) {
      cd.normal_force[k] = cd.lambda[r + 2];
      cd.tangential_force.row(k) = cd.lambda.segment<2>(r).transpose();
    } else {  // slide: -mu lambda_n along the slip direction (Jf's row)
      const Eigen::Vector2d s = detail::slide_direction(cd.velocity.row(k).head<2>().transpose(), cd.slip_direction[ks]);
      cd.normal_force[k] = cd.lambda[r];
      cd.tangential_force.row(k) = (-c.friction * cd.lambda[r] * s).transpose();
    }
  }
}

}  // namespace

const Eigen::VectorXd& contact_forward_dynamics(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                                const Eigen::VectorXd& v, const Eigen::VectorXd& tau,
                                                const std::vector<ContactMode>& modes, const ContactOptions& opt) {
  const char* fn = "contact_forward_dynamics";
  detail::check_contact_state(m, cd, q, &v, fn);
  check_sized(tau, m.nv(), "tau", fn);
  m.check_modes(modes, fn);
  cd.a0 = tau - nonlinear_effects(m.robot, cd.robot, q, v);  // RNEA: liMi, v, a_gf
  placements_and_drift(m.robot, cd.robot);
  detail::fill_contact_rows(m, cd, modes);
  factor_inertia(m, cd, q, fn);
  detail::tree_ltdl_solve(cd.LD, m.dof_parent, cd.a0);  // the unconstrained accelerations
  cd.rank = 0;
  cd.lambda.setZero(cd.J.rows());
  cd.ddq = cd.a0;
  if (cd.J.rows() > 0) {
    cd.rhs.noalias() = -cd.drift - cd.J * cd.a0;  // J (a0 + M^-1 Jf^T lambda) = -J_dot v
    if (opt.baumgarte_alpha != 0) cd.rhs -= 2 * opt.baumgarte_alpha * (cd.J * v);
    if (opt.baumgarte_beta != 0)
      for (int k = 0; k < m.ncontacts(); ++k) {
        const auto ks = static_cast<std::size_t>(k);
        const int r = cd.first_row[ks];
        if (r < 0 || m.contacts[ks].type == ContactType::Flat) continue;
        cd.rhs[modes[ks] == ContactMode::Stick ? r + 2 : r] -= opt.baumgarte_beta * opt.baumgarte_beta * cd.gap[k];
      }
    inverse_inertia_times_forces(m, cd);
    cd.rank = delassus_solve(cd, cd.rhs, opt.rank_tolerance, cd.lambda);
    cd.ddq.noalias() += cd.MinvJft * cd.lambda;
  }
  split_forces(m, cd, modes);
  return cd.ddq;
}

Eigen::MatrixXd contact_acceleration_response(const ContactModel& m, ContactData& cd, const Eigen::MatrixXd& X,
                                              const ContactOptions& opt) {
  const std::string fn = "contact_acceleration_response";
  if (X.rows() != m.nv() || !X.allFinite())
    throw ArgumentError(fn + ": X must be a finite nv x k matrix (nv = " + std::to_string(m.nv()) + "), got " +
                        std::to_string(X.rows()) + " x " + std::to_string(X.cols()));
  if (!cd.fits(m) || cd.LD.rows() != m.nv())
    throw ArgumentError(fn + ": call contact_forward_dynamics with this ContactData first");
  Eigen::MatrixXd Y = X;
  detail::tree_ltdl_solve(cd.LD, m.dof_parent, Y);  // M^-1 X
  if (cd.J.rows() == 0) return Y;
  // J (M^-1 X + M^-1 Jf^T dLambda) = 0, every column with one factorization of the Delassus matrix
  const Eigen::MatrixXd R = -(cd.J * Y);
  Eigen::MatrixXd dLambda;
  delassus_solve(cd, R, opt.rank_tolerance, dLambda);
  Y.noalias() += cd.MinvJft * dLambda;
  return Y;
}

const Eigen::VectorXd& contact_impulse(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& v_before, const std::vector<ContactMode>& modes,
                                       const ContactOptions& opt) {
  const char* fn = "contact_impulse";
  detail::check_contact_state(m, cd, q, &v_before, fn);
  m.check_modes(modes, fn);
  forward_kinematics(m.robot, cd.robot, q, v_before);  // placements and velocities (no drift needed)
  detail::fill_contact_rows(m, cd, modes);
  cd.rank = 0;
  cd.lambda.setZero(cd.J.rows());
  cd.v_after = v_before;
  if (cd.J.rows() > 0) {
    factor_inertia(m, cd, q, fn);
    // J v+ = -E J v-: the rows' velocity change is -(1 + E) J v-
    cd.rhs.noalias() = -(cd.J * v_before);
    for (int k = 0; k < m.ncontacts(); ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const int r = cd.first_row[ks];
      if (r < 0 || m.contacts[ks].type == ContactType::Flat) continue;
      const int nr = modes[ks] == ContactMode::Stick ? r + 2 : r;
      cd.rhs[nr] *= 1 + (opt.plastic ? 0.0 : m.contacts[ks].restitution);
    }
    if (m.impact_locked_dofs.empty())
      inverse_inertia_times_forces(m, cd);
    else
      inverse_inertia_times_forces_locked(m, cd);
    cd.rank = delassus_solve(cd, cd.rhs, opt.rank_tolerance, cd.lambda);
    cd.v_after.noalias() += cd.MinvJft * cd.lambda;
  }
  split_forces(m, cd, modes);
  return cd.v_after;
}

}  // namespace flexdyn
