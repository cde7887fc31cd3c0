// Contact gaps, velocities and constraint rows (contact/contact_kinematics.hpp).
#include "flexdyn/contact/contact_kinematics.hpp"

#include "contact_rows.hpp"
#include "flexdyn/algorithm/kinematics.hpp"

namespace flexdyn {

ContactData::ContactData(const ContactModel& m)
    : robot(m.robot), gap(Eigen::VectorXd::Zero(m.ncontacts())), velocity(Eigen::MatrixXd::Zero(m.ncontacts(), 3)),
      first_row(static_cast<std::size_t>(m.ncontacts()), -1),
      slip_direction(static_cast<std::size_t>(m.ncontacts()), Eigen::Vector2d(1, 0)),
      ddq(Eigen::VectorXd::Zero(m.nv())), v_after(Eigen::VectorXd::Zero(m.nv())),
      normal_force(Eigen::VectorXd::Zero(m.ncontacts())), tangential_force(Eigen::MatrixXd::Zero(m.ncontacts(), 2)),
      fext(static_cast<std::size_t>(m.robot.njoints), Vector6<double>::Zero()) {}

namespace detail {

void check_contact_state(const ContactModel& m, const ContactData& cd, const Eigen::VectorXd& q,
                         const Eigen::VectorXd* v, const char* fn) {
  if (!cd.fits(m)) throw ArgumentError(std::string(fn) + ": the ContactData was made for another model");
  if (q.size() != m.nq()) throw ArgumentError(std::string(fn) + ": q has size " + std::to_string(q.size()) +
                                              ", expected " + std::to_string(m.nq()));
  if (!q.allFinite()) throw ArgumentError(std::string(fn) + ": q has non-finite entries");
  if (v && v->size() != m.nv()) throw ArgumentError(std::string(fn) + ": v has size " + std::to_string(v->size()) +
                                                    ", expected " + std::to_string(m.nv()));
  if (v && !v->allFinite()) throw ArgumentError(std::string(fn) + ": v has non-finite entries");
}

}  // namespace detail

namespace {

using detail::check_contact_state;

/// Column a of joint i's motion subspace as a world spatial motion (at the world origin).
Vector6<double> world_column(const Model& model, const Data& d, int i, int a) {
  const auto& jm = model.joints[static_cast<std::size_t>(i)];
  return d.oMi[static_cast<std::size_t>(i)].act_motion(jm.type == JointType::FreeFlyer ? Vector6<double>(Vector6<double>::Unit(a))
                                                                                     : jm.S_col);
}

SE3 contact_placement(const ContactModel& m, const ContactData& cd, int k) {
  return cd.robot.oMi[m.joint[static_cast<std::size_t>(k)]] * m.joint_placement[static_cast<std::size_t>(k)];
}

void fill_gaps(const ContactModel& m, ContactData& cd, bool with_velocity) {
  for (int k = 0; k < m.ncontacts(); ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const Contact& c = m.contacts[ks];
    const SE3 oMc = contact_placement(m, cd, k);
    cd.gap[k] = c.normal.dot(oMc.p) - c.offset;
    if (!with_velocity) continue;
    const Vector6<double> vc = m.joint_placement[ks].act_inv_motion(cd.robot.v[m.joint[ks]]);
    cd.velocity.row(k) = (m.basis[ks].transpose() * (oMc.R * vc.head<3>())).transpose();
  }
}

}  // namespace

const Eigen::VectorXd& contact_gaps(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q) {
  check_contact_state(m, cd, q, nullptr, "contact_gaps");
  forward_kinematics(m.robot, cd.robot, q);
  fill_gaps(m, cd, false);
  return cd.gap;
}

const Eigen::VectorXd& contact_gaps(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& v) {
  check_contact_state(m, cd, q, &v, "contact_gaps");
  forward_kinematics(m.robot, cd.robot, q, v);
  fill_gaps(m, cd, true);
  return cd.gap;
}

void contact_rows(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                  const std::vector<ContactMode>& modes) {
  check_contact_state(m, cd, q, &v, "contact_rows");
  m.check_modes(modes, "contact_rows");
  forward_kinematics(m.robot, cd.robot, q, v, cd.robot.zero_nv);  // placements, v and the drift a (ddq = 0)
  detail::fill_contact_rows(m, cd, modes);
}

namespace detail {

void fill_contact_rows(const ContactModel& m, ContactData& cd, const std::vector<ContactMode>& modes) {
  const int nr = m.rows(modes), nv = m.nv();
  fill_gaps(m, cd, true);
  cd.J.setZero(nr, nv);
  cd.Jf.setZero(nr, nv);
  cd.drift.setZero(nr);
  int row = 0;
  for (int k = 0; k < m.ncontacts(); ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const ContactMode mode = modes[ks];
    cd.first_row[ks] = mode == ContactMode::Open ? -1 : row;
    if (mode == ContactMode::Open) continue;
    const Contact& c = m.contacts[ks];
    const int j = m.joint[ks];
    const SE3& jMc = m.joint_placement[ks];
    const SE3 oMc = contact_placement(m, cd, k);
    const Eigen::Matrix3d& B = m.basis[ks];
    const Vector6<double> vc = jMc.act_inv_motion(cd.robot.v[j]), ac = jMc.act_inv_motion(cd.robot.a[j]);
    if (c.type == ContactType::Flat) {
      for (int i = j; i > 0; i = m.robot.parents[i])
        for (int a = 0; a < m.robot.joints[i].nv(); ++a)
          cd.J.block<6, 1>(row, m.robot.joints[i].idx_v + a) = oMc.act_inv_motion(world_column(m.robot, cd.robot, i, a));
      cd.Jf.middleRows(row, 6) = cd.J.middleRows(row, 6);
      cd.drift.segment<6>(row) = ac;  // d/dt of the body twist
      row += 6;
      continue;
    }
    // point: the world velocity of the point in the basis [t1 t2 n]; its classical acceleration
    Eigen::Matrix<double, 3, Eigen::Dynamic> Jp = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, nv);
    for (int i = j; i > 0; i = m.robot.parents[i])
      for (int a = 0; a < m.robot.joints[i].nv(); ++a) {
        const Vector6<double> Jw = world_column(m.robot, cd.robot, i, a);
        Jp.col(m.robot.joints[i].idx_v + a) = B.transpose() * (Jw.head<3>() + Jw.tail<3>().cross(oMc.p));
      }
    const Eigen::Vector3d acc = B.transpose() * (oMc.R * (ac.head<3>() + vc.tail<3>().cross(vc.head<3>())));
    if (mode == ContactMode::Stick) {
      cd.J.middleRows(row, 3) = Jp;
      cd.Jf.middleRows(row, 3) = Jp;
      cd.drift.segment<3>(row) = acc;
      row += 3;
      continue;
    }
    Eigen::Vector2d s = cd.velocity.row(k).head<2>().transpose();
    s = s.norm() > kSlipSpeed ? Eigen::Vector2d(s.normalized()) : cd.slip_direction[ks].normalized();
    cd.J.row(row) = Jp.row(2);
    cd.Jf.row(row) = Jp.row(2) - c.friction * (s[0] * Jp.row(0) + s[1] * Jp.row(1));
    cd.drift[row] = acc[2];
    row += 1;
  }
}

}  // namespace detail
}  // namespace flexdyn
