// The mode logic of rigid contact (contact/contact_modes.hpp).
#include "flexdyn/contact/contact_modes.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "contact_rows.hpp"
#include "flexdyn/algorithm/kinematics.hpp"
#include "../numerics/number_text.hpp"

namespace flexdyn {

namespace {

using detail::number;

int max_changes(const ContactModel& m, const ContactOptions& opt) {
  return opt.max_mode_changes > 0 ? opt.max_mode_changes : 4 * m.ncontacts() + 8;
}

/// The acceleration of contact k's point relative to its surface for the joint accelerations a
/// (classical, m/s^2), in its basis (t1, t2, n).
Eigen::Vector3d point_acceleration(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& v, const Eigen::VectorXd& a, int k) {
  forward_kinematics(m.robot, cd.robot, q, v, a);
  const detail::PointMotion pm = detail::point_motion(m, cd.robot, k, true, true);
  return pm.B.transpose() * pm.a_rel;
}

/// Names the contacts of a list of changes, for the error of a resolution that does not settle.
std::string describe(const ContactModel& m, const std::vector<ContactModeChange>& changes) {
  std::ostringstream os;
  const std::size_t first = changes.size() > 6 ? changes.size() - 6 : 0;
  for (std::size_t i = first; i < changes.size(); ++i)
    os << (i > first ? "; " : "") << "'" << m.contacts[static_cast<std::size_t>(changes[i].contact)].name << "' "
       << to_string(changes[i].from) << " -> " << to_string(changes[i].to) << " (" << changes[i].cause << ")";
  return os.str();
}

[[noreturn]] void unresolved(const ContactModel& m, const std::vector<ContactModeChange>& changes, const char* why) {
  throw SimulationError(std::string("contact modes: ") + why +
                        ": the rigid contact problem has no consistent solution here (Painleve-type inconsistency, "
                        "or friction that cannot decide between stick and slip); the last changes: " +
                        describe(m, changes));
}

}  // namespace

std::vector<ContactModeChange> consistent_modes(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                                const Eigen::VectorXd& v, const Eigen::VectorXd& tau,
                                                std::vector<ContactMode>& modes, const ContactOptions& opt) {
  m.check_modes(modes, "consistent_modes");
  std::vector<ContactModeChange> changes;
  std::set<std::vector<ContactMode>> seen{modes};
  std::vector<bool> turned(modes.size(), false);  // per contact: its slide from rest tried the other way
  for (;;) {
    const Eigen::VectorXd& a = contact_forward_dynamics(m, cd, q, v, tau, modes, opt);
    const double ftol = 1e-9 * (1 + (cd.lambda.size() ? cd.lambda.cwiseAbs().maxCoeff() : 0.0));
    const double atol = 1e-9 * (1 + a.cwiseAbs().maxCoeff());
    ContactModeChange c;
    c.contact = -1;
    for (int k = 0; k < m.ncontacts() && c.contact < 0; ++k) {  // lift-off first
      const auto ks = static_cast<std::size_t>(k);
      if (modes[ks] != ContactMode::Open && !m.contacts[ks].bilateral && cd.normal_force[k] < -ftol)
        c = {k, modes[ks], ContactMode::Open, "normal force " + number(cd.normal_force[k]) + " N < 0: lifts off"};
    }
    for (int k = 0; k < m.ncontacts() && c.contact < 0; ++k) {  // then slip
      const auto ks = static_cast<std::size_t>(k);
      const Contact& ct = m.contacts[ks];
      if (modes[ks] != ContactMode::Stick || ct.type != ContactType::Point || ct.bilateral) continue;
      const Eigen::Vector2d ft = cd.tangential_force.row(k).transpose();
      if (ft.norm() > ct.friction * cd.normal_force[k] + ftol) {
        c = {k, ContactMode::Stick, ContactMode::Slide,
             "tangential force " + number(ft.norm()) + " N > mu lambda_n = " +
                 number(ct.friction * cd.normal_force[k]) + " N: slips"};
        cd.slip_direction[ks] = -ft.normalized();
      }
    }
    for (int k = 0; k < m.ncontacts() && c.contact < 0; ++k) {  // then a slide from rest that goes backwards
      const auto ks = static_cast<std::size_t>(k);
      const Contact& ct = m.contacts[ks];
      if (modes[ks] != ContactMode::Slide || ct.type != ContactType::Point || ct.bilateral || ct.friction == 0) continue;
      if (cd.velocity.row(k).head<2>().norm() > kSlipSpeed) continue;
      const double back = point_acceleration(m, cd, q, v, a, k).head<2>().dot(cd.slip_direction[ks]);
      if (!(back < -atol)) continue;
      // its friction, mu lambda_n against the slip, would drive it the other way: it slides the
      // other way (coupled through the normal force, the slide from rest need not oppose the force
      // sticking needed), and where that goes backwards too, it holds
      const std::string why = "slipping from rest, its friction would accelerate it backwards at " + number(back) + " m/s^2: ";
      if (turned[ks]) {
        c = {k, ContactMode::Slide, ContactMode::Stick, why + "sticks"};
      } else {
        turned[ks] = true;
        cd.slip_direction[ks] = -cd.slip_direction[ks];
        c = {k, ContactMode::Slide, ContactMode::Slide, why + "slides the other way"};
      }
    }
    for (int k = 0; k < m.ncontacts() && c.contact < 0; ++k) {  // then an open point at rest on its plane
      const auto ks = static_cast<std::size_t>(k);
      if (modes[ks] != ContactMode::Open || std::abs(cd.gap[k]) > opt.gap_tolerance ||
          std::abs(cd.velocity(k, 2)) > opt.rest_speed)
        continue;
      const double an = point_acceleration(m, cd, q, v, a, k).z();
      if (!(an < -atol)) continue;
      // it closes sliding when it moves along the plane (or has no friction), else sticking
      const Eigen::Vector2d vt = cd.velocity.row(k).head<2>().transpose();
      const bool slides = m.contacts[ks].type == ContactType::Point && (vt.norm() > kSlipSpeed || m.contacts[ks].friction == 0);
      if (vt.norm() > kSlipSpeed) cd.slip_direction[ks] = vt.normalized();
      c = {k, ContactMode::Open, slides ? ContactMode::Slide : ContactMode::Stick,
           "on its plane and accelerating into it at " + number(an) + " m/s^2: closes"};
    }
    if (c.contact < 0) return changes;
    modes[static_cast<std::size_t>(c.contact)] = c.to;
    changes.push_back(c);
    if (c.from != c.to && !seen.insert(modes).second) unresolved(m, changes, "the modes came back to an earlier set");
    if (static_cast<int>(changes.size()) > max_changes(m, opt)) unresolved(m, changes, "too many mode changes");
  }
}

std::vector<ContactModeChange> resolve_impact(const ContactModel& m, ContactData& cd, const Eigen::VectorXd& q,
                                              const Eigen::VectorXd& v_before, std::vector<ContactMode>& modes, int k,
                                              const ContactOptions& opt_in) {
  m.check_modes(modes, "resolve_impact");
  if (k < 0 || k >= m.ncontacts()) throw ArgumentError("resolve_impact: contact index out of range");
  contact_gaps(m, cd, q, v_before);
  const Eigen::MatrixXd v_pre = cd.velocity;  // per contact, before the impact
  const auto ks = static_cast<std::size_t>(k);
  const Contact& ct = m.contacts[ks];
  ContactOptions opt = opt_in;
  const double speed = -v_pre(k, 2);
  if (speed * ct.restitution <= opt.rest_speed) opt.plastic = true;  // it would bounce off slower than rest_speed
  // a grazing landing (no faster than rest_speed, or already leaving): an impulse that small cannot
  // unload a contact that carries a finite force, so the closed contacts are not released for it
  const bool grazing = speed <= opt.rest_speed;
  const std::vector<ContactMode> modes_before = modes;
  std::vector<ContactModeChange> changes;
  const bool slides = ct.type == ContactType::Point && ct.friction == 0;
  changes.push_back({k, modes[ks], slides ? ContactMode::Slide : ContactMode::Stick,
                     "gap closed at " + number(speed) + " m/s"});
  modes[ks] = changes.back().to;
  for (int j = 0; j < m.ncontacts(); ++j) {  // the landing releases the bilateral contacts that held
    const auto js = static_cast<std::size_t>(j);
    if (j == k || !m.contacts[js].bilateral || modes[js] == ContactMode::Open) continue;
    changes.push_back({j, modes[js], ContactMode::Open, "bilateral: released as '" + ct.name + "' lands"});
    modes[js] = ContactMode::Open;
  }
  for (int j = 0; j < m.ncontacts(); ++j) {
    const Eigen::Vector2d vt = v_pre.row(j).head<2>().transpose();
    if (vt.norm() > kSlipSpeed) cd.slip_direction[static_cast<std::size_t>(j)] = vt.normalized();
  }
  std::set<std::vector<ContactMode>> seen{modes};
  for (;;) {
    contact_impulse(m, cd, q, v_before, modes, opt);
    const double tol = 1e-9 * (1 + (cd.lambda.size() ? cd.lambda.cwiseAbs().maxCoeff() : 0.0));
    ContactModeChange c;
    c.contact = -1;
    for (int j = 0; j < m.ncontacts() && c.contact < 0; ++j) {
      const auto js = static_cast<std::size_t>(j);
      if (modes[js] == ContactMode::Open || m.contacts[js].bilateral || !(cd.normal_force[j] < -tol)) continue;
      if (grazing && j != k) continue;
      if (grazing) {  // the grazing point would have to pull to stop: it is not landing, it stays open
        modes = modes_before;
        cd.v_after = v_before;
        cd.lambda.setZero();
        cd.normal_force.setZero();
        cd.tangential_force.setZero();
        return {};
      }
      if (j != k) {
        c = {j, modes[js], ContactMode::Open, "normal impulse " + number(cd.normal_force[j]) + " N s < 0: separates"};
      } else if (modes[js] == ContactMode::Stick && ct.type == ContactType::Point) {
        // the landing point cannot open (it would go on into its plane): stopping its tangential
        // motion would take a pull, so it slides (a slender body striking at a slant)
        c = {j, ContactMode::Stick, ContactMode::Slide,
             "normal impulse " + number(cd.normal_force[j]) + " N s < 0 if it stuck: slides"};
        const Eigen::Vector2d vt = v_pre.row(j).head<2>().transpose();
        const Eigen::Vector2d pt = cd.tangential_force.row(j).transpose();
        cd.slip_direction[js] = vt.norm() > kSlipSpeed ? Eigen::Vector2d(vt.normalized()) : Eigen::Vector2d(-pt.normalized());
      } else {  // (not for one point sliding in a vertical plane: where sticking would pull, sliding pushes)
        changes.push_back({j, modes[js], modes[js], "normal impulse " + number(cd.normal_force[j]) + " N s < 0"});
        const std::string why = "contact '" + ct.name + "' lands at " + number(speed) +
                                " m/s, but its impulse would pull whether it sticks or slides (a frictional impact "
                                "jam: lower its friction, or use compliant contact)";
        unresolved(m, changes, why.c_str());
      }
    }
    for (int j = 0; j < m.ncontacts() && c.contact < 0; ++j) {
      const auto js = static_cast<std::size_t>(j);
      const Contact& cj = m.contacts[js];
      if (modes[js] != ContactMode::Stick || cj.type != ContactType::Point || cj.bilateral) continue;
      const Eigen::Vector2d pt = cd.tangential_force.row(j).transpose();
      if (pt.norm() > cj.friction * cd.normal_force[j] + tol) {
        c = {j, ContactMode::Stick, ContactMode::Slide,
             "tangential impulse " + number(pt.norm()) + " N s outside the friction cone: slides"};
        const Eigen::Vector2d vt = v_pre.row(j).head<2>().transpose();
        cd.slip_direction[js] = vt.norm() > kSlipSpeed ? Eigen::Vector2d(vt.normalized()) : Eigen::Vector2d(-pt.normalized());
      }
    }
    if (c.contact < 0) break;
    modes[static_cast<std::size_t>(c.contact)] = c.to;
    changes.push_back(c);
    if (!seen.insert(modes).second) unresolved(m, changes, "the impact's modes came back to an earlier set");
    if (static_cast<int>(changes.size()) > max_changes(m, opt)) unresolved(m, changes, "too many mode changes in an impact");
  }
  // contacts that leave their plane after the impact (restitution) open
  const Eigen::VectorXd v_after = cd.v_after;
  const Eigen::VectorXd lambda = cd.lambda, fn = cd.normal_force;
  const Eigen::MatrixXd ft = cd.tangential_force;
  contact_gaps(m, cd, q, v_after);
  for (int j = 0; j < m.ncontacts(); ++j) {
    const auto js = static_cast<std::size_t>(j);
    if (modes[js] != ContactMode::Open && m.contacts[js].type == ContactType::Point && !m.contacts[js].bilateral &&
        cd.velocity(j, 2) > opt.rest_speed) {
      changes.push_back({j, modes[js], ContactMode::Open, "bounces off at " + number(cd.velocity(j, 2)) + " m/s"});
      modes[js] = ContactMode::Open;
    }
  }
  cd.v_after = v_after;
  cd.lambda = lambda;
  cd.normal_force = fn;
  cd.tangential_force = ft;
  return changes;
}

}  // namespace flexdyn
