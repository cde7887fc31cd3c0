// ContactModel (contact/contact_model.hpp): a rigid robot and its contacts, validated on add.
#include "flexdyn/contact/contact_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "../numerics/tree_ltdl.hpp"
#include "../numerics/number_text.hpp"

namespace flexdyn {

ContactModel::ContactModel(const Model& r) : robot(r), dof_parent(detail::dof_parents(r)) {}

ContactModel::ContactModel(const CompliantModel& cm)
    : robot(cm.augmented), dof_parent(detail::dof_parents(cm.augmented)),
      compliance(std::make_shared<const CompliantModel>(cm)) {}

namespace {

using detail::number;

}  // namespace

int ContactModel::add_contact(const Contact& c_in) {
  Contact c = c_in;
  const std::string what = "add_contact('" + c.name + "')";
  if (c.name.empty()) throw ArgumentError("add_contact: a contact needs a name");
  for (const Contact& o : contacts)
    if (o.name == c.name) throw ArgumentError(what + ": a contact named '" + c.name + "' already exists");
  bool found = false;
  for (const auto& fr : robot.frames) found = found || fr.name == c.frame;
  if (!found)
    throw ArgumentError(what + ": the model '" + robot.name + "' has no frame (link, joint or operational frame) named '" +
                        c.frame + "'");
  const int f = robot.frame_id(c.frame, FrameType::Body);  // the link when a joint shares its name
  if (!c.point.allFinite()) throw ArgumentError(what + ": the contact point has non-finite coordinates");
  const double nn = c.normal.norm();
  if (!std::isfinite(nn) || nn < 1e-12)
    throw ArgumentError(what + ": the plane normal must be a non-zero finite vector, got (" + number(c.normal.x()) +
                        ", " + number(c.normal.y()) + ", " + number(c.normal.z()) + ")");
  c.normal /= nn;
  if (!std::isfinite(c.offset)) throw ArgumentError(what + ": the plane offset is not finite");
  if (!(c.friction >= 0) || !std::isfinite(c.friction))
    throw ArgumentError(what + ": the friction coefficient mu must be finite and >= 0, got " + number(c.friction));
  if (!(c.restitution >= 0 && c.restitution <= 1))
    throw ArgumentError(what + ": the restitution coefficient must be in [0, 1], got " + number(c.restitution));
  if (!(c.stiffness > 0) || !std::isfinite(c.stiffness))
    throw ArgumentError(what + ": the contact stiffness must be positive and finite, got " + number(c.stiffness));
  if (!(c.dissipation >= 0) || !std::isfinite(c.dissipation))
    throw ArgumentError(what + ": the Hunt-Crossley dissipation must be finite and >= 0, got " + number(c.dissipation));
  if (!(c.stiction_speed > 0) || !std::isfinite(c.stiction_speed))
    throw ArgumentError(what + ": the stiction speed must be positive and finite, got " + number(c.stiction_speed));
  const FrameTpl<double>& fr = robot.frames[static_cast<std::size_t>(f)];
  int sj = 0;
  SE3 sp;
  if (!c.surface.empty()) {
    bool has = false;
    for (const auto& sf : robot.frames) has = has || sf.name == c.surface;
    if (!has)
      throw ArgumentError(what + ": the model '" + robot.name + "' has no frame named '" + c.surface +
                          "' for the contact's surface");
    const FrameTpl<double>& s = robot.frames[static_cast<std::size_t>(robot.frame_id(c.surface, FrameType::Body))];
    sj = s.parent_joint;
    sp = s.placement;
    if (sj == fr.parent_joint)
      throw ArgumentError(what + ": the surface '" + c.surface + "' is on the contact's own link (joint '" +
                          robot.names[static_cast<std::size_t>(sj)] + "'): a link cannot touch itself");
    if (c.type == ContactType::Flat)
      throw ArgumentError(what + ": a flat contact takes a world plane; against the surface '" + c.surface +
                          "' use its corner points");
  }
  contacts.push_back(c);
  surface_joint.push_back(sj);
  surface_placement.push_back(sp);
  frame_ids.push_back(f);
  joint.push_back(fr.parent_joint);
  joint_placement.push_back(fr.placement * SE3(Eigen::Matrix3d::Identity(), c.point));
  basis.push_back(contact_basis(c.normal));
  return ncontacts() - 1;
}

int ContactModel::contact_id(const std::string& name) const {
  std::string names;
  for (int k = 0; k < ncontacts(); ++k) {
    if (contacts[static_cast<std::size_t>(k)].name == name) return k;
    names += (k ? ", '" : "'") + contacts[static_cast<std::size_t>(k)].name + "'";
  }
  throw ArgumentError("no contact named '" + name + "' (the model's contacts: " + (names.empty() ? "none" : names) + ")");
}

void ContactModel::lock_at_impact(const std::string& name) {
  int j = -1;
  for (int i = 1; i < robot.njoints; ++i)
    if (robot.names[static_cast<std::size_t>(i)] == name) j = i;
  if (j < 0) {
    std::string names;
    for (int i = 1; i < robot.njoints; ++i) names += (i > 1 ? ", '" : "'") + robot.names[static_cast<std::size_t>(i)] + "'";
    throw ArgumentError("lock_at_impact: the model '" + robot.name + "' has no joint named '" + name +
                        "' (its joints: " + (names.empty() ? "none" : names) + ")");
  }
  const auto& jt = robot.joints[static_cast<std::size_t>(j)];
  if (jt.type == JointType::FreeFlyer || jt.type == JointType::Planar)
    throw ArgumentError("lock_at_impact('" + name + "'): a floating base's joint moves the robot in the world; lock the "
                        "actuated joints only");
  for (int k = 0; k < jt.nv(); ++k) impact_locked_dofs.push_back(jt.idx_v + k);
  std::sort(impact_locked_dofs.begin(), impact_locked_dofs.end());
  impact_locked_dofs.erase(std::unique(impact_locked_dofs.begin(), impact_locked_dofs.end()), impact_locked_dofs.end());
}

int ContactModel::rows(const std::vector<ContactMode>& modes) const {
  int r = 0;
  for (std::size_t k = 0; k < modes.size() && k < contacts.size(); ++k) r += contacts[k].rows(modes[k]);
  return r;
}

void ContactModel::check_modes(const std::vector<ContactMode>& modes, const std::string& fn) const {
  if (static_cast<int>(modes.size()) != ncontacts())
    throw ArgumentError(fn + ": expected one mode per contact (" + std::to_string(ncontacts()) + "), got " +
                        std::to_string(modes.size()));
  for (std::size_t k = 0; k < modes.size(); ++k)
    if (modes[k] == ContactMode::Slide && contacts[k].type == ContactType::Flat)
      throw ArgumentError(fn + ": contact '" + contacts[k].name +
                          "' is flat: a flat contact sticks or opens (model a sliding sole by its corner points)");
}

}  // namespace flexdyn
