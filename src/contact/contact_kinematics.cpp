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

/// A frame fixed in joint j at placement jMf: its world placement, and (when asked) the world
/// velocity and classical acceleration of its origin and the world angular velocity and
/// acceleration of its body, from d's v and a.
struct FrameMotion {
  SE3 oMf;
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), alpha = Eigen::Vector3d::Zero();
};

FrameMotion frame_motion(const Data& d, int j, const SE3& jMf, bool velocity, bool acceleration) {
  FrameMotion f;
  const auto js = static_cast<std::size_t>(j);
  f.oMf = d.oMi[js] * jMf;
  if (!velocity || j == 0) return f;
  const Vector6<double> vf = jMf.act_inv_motion(d.v[js]);
  f.v = f.oMf.R * vf.head<3>();
  f.w = f.oMf.R * vf.tail<3>();
  if (!acceleration) return f;
  const Vector6<double> af = jMf.act_inv_motion(d.a[js]);
  f.a = f.oMf.R * (af.head<3>() + vf.tail<3>().cross(vf.head<3>()));
  f.alpha = f.oMf.R * af.tail<3>();
  return f;
}

void fill_gaps(const ContactModel& m, ContactData& cd, bool with_velocity) {
  for (int k = 0; k < m.ncontacts(); ++k) {
    const detail::PointMotion pm = detail::point_motion(m, cd.robot, k, with_velocity, false);
    cd.gap[k] = pm.gap;
    if (with_velocity) cd.velocity.row(k) = (pm.B.transpose() * pm.v_rel).transpose();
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

PointMotion point_motion(const ContactModel& m, const Data& d, int k, bool velocity, bool acceleration) {
  const auto ks = static_cast<std::size_t>(k);
  const Contact& c = m.contacts[ks];
  const FrameMotion pt = frame_motion(d, m.joint[ks], m.joint_placement[ks], velocity, acceleration);
  const FrameMotion s = frame_motion(d, m.surface_joint[ks], m.surface_placement[ks], velocity, acceleration);
  PointMotion pm;
  pm.p = pt.oMf.p;
  pm.B = s.oMf.R * m.basis[ks];
  const Eigen::Vector3d r = pm.p - s.oMf.p;
  pm.gap = pm.B.col(2).dot(r) - c.offset;
  if (!velocity) return pm;
  const Eigen::Vector3d dv = pt.v - s.v;
  pm.v_rel = dv - s.w.cross(r);
  if (acceleration) pm.a_rel = pt.a - s.a - s.alpha.cross(r) - s.w.cross(dv) - s.w.cross(pm.v_rel);
  return pm;
}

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
    if (c.type == ContactType::Flat) {  // (world planes only: ContactModel::add_contact)
      const SE3 oMc = contact_placement(m, cd, k);
      const Vector6<double> ac = jMc.act_inv_motion(cd.robot.a[j]);
      for (int i = j; i > 0; i = m.robot.parents[i])
        for (int a = 0; a < m.robot.joints[i].nv(); ++a)
          cd.J.block<6, 1>(row, m.robot.joints[i].idx_v + a) = oMc.act_inv_motion(world_column(m.robot, cd.robot, i, a));
      cd.Jf.middleRows(row, 6) = cd.J.middleRows(row, 6);
      cd.drift.segment<6>(row) = ac;  // d/dt of the body twist
      row += 6;
      continue;
    }
    // point: its velocity relative to the surface (the world, or a link's material point at it) in
    // the surface's basis [t1 t2 n]; the drift, the classical acceleration of its position in the
    // surface frame (point_motion)
    const PointMotion pm = point_motion(m, cd.robot, k, true, true);
    Eigen::Matrix<double, 3, Eigen::Dynamic> Jp = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, nv);
    for (int side = 0; side < 2; ++side)  // + the point's link chain, - the surface's
      for (int i = side == 0 ? j : m.surface_joint[ks]; i > 0; i = m.robot.parents[i])
        for (int a = 0; a < m.robot.joints[i].nv(); ++a) {
          const Vector6<double> Jw = world_column(m.robot, cd.robot, i, a);
          const Eigen::Vector3d col = pm.B.transpose() * (Jw.head<3>() + Jw.tail<3>().cross(pm.p));
          Jp.col(m.robot.joints[i].idx_v + a) += side == 0 ? col : Eigen::Vector3d(-col);
        }
    const Eigen::Vector3d acc = pm.B.transpose() * pm.a_rel;
    if (mode == ContactMode::Stick) {
      cd.J.middleRows(row, 3) = Jp;
      cd.Jf.middleRows(row, 3) = Jp;
      cd.drift.segment<3>(row) = acc;
      row += 3;
      continue;
    }
    const Eigen::Vector2d s = detail::slide_direction(cd.velocity.row(k).head<2>().transpose(), cd.slip_direction[ks]);
    cd.J.row(row) = Jp.row(2);
    cd.Jf.row(row) = Jp.row(2) - c.friction * (s[0] * Jp.row(0) + s[1] * Jp.row(1));
    cd.drift[row] = acc[2];
    row += 1;
  }
}

}  // namespace detail
}  // namespace flexdyn
