// Rigid contact dynamics and the impact map (contact/contact_dynamics.hpp).
#include "flexdyn/contact/contact_dynamics.hpp"

#include <Eigen/Cholesky>

#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/rnea.hpp"
#include "../numerics/psd_solve.hpp"

namespace flexdyn {

namespace {

void check_sized(const Eigen::VectorXd& x, int n, const char* what, const char* fn) {
  if (x.size() != n)
    throw ArgumentError(std::string(fn) + ": " + what + " has size " + std::to_string(x.size()) + ", expected " +
                        std::to_string(n));
  if (!x.allFinite()) throw ArgumentError(std::string(fn) + ": " + what + " has non-finite entries");
}

bool symmetric_rows(const ContactData& cd) { return cd.J == cd.Jf; }

/// Delassus solve J M^-1 Jf^T lambda = rhs (M^-1 Jf^T returned in MinvJft).
int delassus_solve(const ContactData& cd, const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& rhs,
                   double tol, Eigen::MatrixXd& MinvJft, Eigen::VectorXd& lambda) {
  MinvJft = llt.solve(cd.Jf.transpose());
  const Eigen::MatrixXd G = cd.J * MinvJft;
  return symmetric_rows(cd) ? detail::psd_pinv_solve(G, rhs, tol, lambda) : detail::pinv_solve(G, rhs, tol, lambda);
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
      Eigen::Vector2d s = cd.velocity.row(k).head<2>().transpose();
      s = s.norm() > kSlipSpeed ? Eigen::Vector2d(s.normalized()) : cd.slip_direction[ks].normalized();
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
  check_sized(tau, m.nv(), "tau", fn);
  contact_rows(m, cd, q, v, modes);  // checks q, v and the modes
  cd.M = crba(m.robot, cd.robot, q);
  const Eigen::VectorXd h = nonlinear_effects(m.robot, cd.robot, q, v);
  const Eigen::LLT<Eigen::MatrixXd> llt(cd.M);
  const Eigen::VectorXd a0 = llt.solve(tau - h);
  cd.rank = 0;
  cd.lambda.setZero(cd.J.rows());
  if (cd.J.rows() == 0) {
    cd.ddq = a0;
    split_forces(m, cd, modes);
    return cd.ddq;
  }
  Eigen::VectorXd rhs = -cd.drift - cd.J * a0;  // J (a0 + M^-1 Jf^T lambda) = -J_dot v
  if (opt.baumgarte_alpha != 0) rhs -= 2 * opt.baumgarte_alpha * (cd.J * v);
  if (opt.baumgarte_beta != 0)
    for (int k = 0; k < m.ncontacts(); ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const int r = cd.first_row[ks];
      if (r < 0 || m.contacts[ks].type == ContactType::Flat) continue;
      rhs[modes[ks] == ContactMode::Stick ? r + 2 : r] -= opt.baumgarte_beta * opt.baumgarte_beta * cd.gap[k];
    }
  Eigen::MatrixXd MinvJft;
  cd.rank = delassus_solve(cd, llt, rhs, opt.rank_tolerance, MinvJft, cd.lambda);
  cd.ddq = a0 + MinvJft * cd.lambda;
  split_forces(m, cd, modes);
  return cd.ddq;
}

const Eigen::VectorXd& contact_impulse(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& v_before, const std::vector<ContactMode>& modes,
                                       const ContactOptions& opt) {
  contact_rows(m, cd, q, v_before, modes);  // checks q, v and the modes
  cd.M = crba(m.robot, cd.robot, q);
  const Eigen::LLT<Eigen::MatrixXd> llt(cd.M);
  cd.rank = 0;
  cd.lambda.setZero(cd.J.rows());
  cd.v_after = v_before;
  if (cd.J.rows() > 0) {
    // J v+ = -E J v-: the rows' velocity change is -(1 + E) J v-
    Eigen::VectorXd rhs = -(cd.J * v_before);
    for (int k = 0; k < m.ncontacts(); ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const int r = cd.first_row[ks];
      if (r < 0 || m.contacts[ks].type == ContactType::Flat) continue;
      const int nr = modes[ks] == ContactMode::Stick ? r + 2 : r;
      rhs[nr] *= 1 + (opt.plastic ? 0.0 : m.contacts[ks].restitution);
    }
    Eigen::MatrixXd MinvJft;
    cd.rank = delassus_solve(cd, llt, rhs, opt.rank_tolerance, MinvJft, cd.lambda);
    cd.v_after += MinvJft * cd.lambda;
  }
  split_forces(m, cd, modes);
  return cd.v_after;
}

}  // namespace flexdyn
