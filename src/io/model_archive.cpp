// Model archives (io/model_archive.hpp): the writers and the readers, one pair per model.
#include "flexdyn/io/model_archive.hpp"

#include "archive_stream.hpp"

namespace flexdyn {

namespace {

using detail::ArchiveReader;
using detail::ArchiveWriter;

constexpr int kVersion = 1;

void put(ArchiveWriter& w, const SE3& X) {
  w.put(X.R);
  w.put(X.p);
}
SE3 get_se3(ArchiveReader& r) {
  SE3 X;
  r.get(X.R);
  r.get(X.p);
  return X;
}

void put(ArchiveWriter& w, const Inertia& I) {
  w.put(I.mass);
  w.put(I.com);
  w.put(I.I_c);
}
Inertia get_inertia(ArchiveReader& r) {
  Inertia I;
  I.mass = r.get_double();
  r.get(I.com);
  r.get(I.I_c);
  return I;
}

void put(ArchiveWriter& w, const FrictionLaw& f) {
  w.put(static_cast<int>(f.kind));
  for (double x : {f.coulomb, f.viscous, f.breakaway_level, f.stribeck_velocity, f.stribeck_exponent, f.a1, f.a2,
                   f.lambda, f.sigma0, f.sigma1})
    w.put(x);
}
FrictionLaw get_friction(ArchiveReader& r) {
  FrictionLaw f;
  f.kind = static_cast<FrictionKind>(r.get_int(0, static_cast<int>(FrictionKind::LuGre)));
  for (double* x : {&f.coulomb, &f.viscous, &f.breakaway_level, &f.stribeck_velocity, &f.stribeck_exponent, &f.a1,
                    &f.a2, &f.lambda, &f.sigma0, &f.sigma1})
    *x = r.get_double();
  return f;
}

void put(ArchiveWriter& w, const CompliantJointParams& p) {
  for (const auto* m : {&p.K_t, &p.B_t, &p.K_r, &p.B_r}) w.put(*m);
  w.put(p.backlash);
  w.put(static_cast<int>(p.backlash_law));
  w.put(p.hertz_stiffness);
  w.put(p.hertz_exponent);
  w.put(p.hunt_crossley);
  w.put(static_cast<int>(p.drive));
  w.put(p.rotor_inertia);
  w.put(p.rotor_damping);
  w.put(p.gear_ratio);
  w.put(p.motor_constant);
  put(w, p.rotor_friction);
  put(w, p.joint_friction);
  w.put(p.friction_epsilon);
  w.put(p.kp);
  w.put(p.kv);
}
CompliantJointParams get_params(ArchiveReader& r) {
  CompliantJointParams p;
  for (auto* m : {&p.K_t, &p.B_t, &p.K_r, &p.B_r}) r.get(*m);
  p.backlash = r.get_double();
  p.backlash_law = static_cast<BacklashLaw>(r.get_int(0, static_cast<int>(BacklashLaw::ContinuousTorque)));
  p.hertz_stiffness = r.get_double();
  p.hertz_exponent = r.get_double();
  p.hunt_crossley = r.get_double();
  p.drive = static_cast<DriveType>(r.get_int(0, static_cast<int>(DriveType::Direct)));
  r.get(p.rotor_inertia);
  p.rotor_damping = r.get_double();
  p.gear_ratio = r.get_double();
  p.motor_constant = r.get_double();
  p.rotor_friction = get_friction(r);
  p.joint_friction = get_friction(r);
  p.friction_epsilon = r.get_double();
  p.kp = r.get_double();
  p.kv = r.get_double();
  return p;
}

/// A vector of the model's that must have `n` entries.
Eigen::VectorXd get_sized(ArchiveReader& r, Eigen::Index n, const char* name) {
  Eigen::VectorXd v = r.field(name).get_vector();
  if (v.size() != n)
    throw ArgumentError(std::string("Model archive: ") + name + " has " + std::to_string(v.size()) +
                        " entries for a model of size " + std::to_string(n));
  return v;
}

/// The archive of a model built from another: that one's archive under its own kind.
std::string wrapped(const char* kind, const std::string& inner) {
  ArchiveWriter w(kind, kVersion);
  w.put(inner);
  return w.text();
}
std::string unwrapped(const std::string& text, const char* kind, const char* what) {
  ArchiveReader r(text, kind, kVersion);
  std::string inner = r.field(what).get_string();
  r.field("the end").finish();
  return inner;
}

}  // namespace

// ---- rigid Model ------------------------------------------------------------------------------

std::string to_archive(const Model& m) {
  ArchiveWriter w("Model", kVersion);
  w.put(m.name);
  w.put(m.gravity);
  w.put(m.njoints);
  for (int i = 1; i < m.njoints; ++i) {
    w.put(m.parents[i]);
    w.put(m.names[i]);
    w.put(static_cast<int>(m.joints[i].type));
    w.put(m.joints[i].axis);
    put(w, m.placements[i]);
    put(w, m.inertias[i]);
  }
  w.put(m.nframes());
  for (const auto& f : m.frames) {
    w.put(f.name);
    w.put(f.parent_joint);
    w.put(f.parent_frame);
    put(w, f.placement);
    w.put(static_cast<int>(f.type));
  }
  for (const auto* v : {&m.lower_position_limit, &m.upper_position_limit, &m.velocity_limit, &m.effort_limit,
                        &m.damping, &m.friction, &m.armature})
    w.put_vector(*v);
  w.put_strings(m.warnings);
  return w.text();
}

Model model_from_archive(const std::string& text) {
  ArchiveReader r(text, "Model", kVersion);
  Model m;
  m.name = r.field("the name").get_string();
  r.field("the gravity").get(m.gravity);
  const int nj = r.field("the joint count").get_int(1, 1 << 20);
  for (int i = 1; i < nj; ++i) {
    r.field("joint " + std::to_string(i));
    const int parent = r.get_int();
    const std::string name = r.get_string();
    const auto type = static_cast<JointType>(r.get_int(0, static_cast<int>(JointType::Planar)));
    const auto axis = r.get_fixed<3, 1>();
    const SE3 placement = get_se3(r);
    const Inertia body = get_inertia(r);
    const int id = m.add_joint(parent, JointModelTpl<double>::make(type, axis), placement, name);
    m.append_body(id, body);  // the checks; then the bits as written
    m.inertias[id] = body;
    if (type != JointType::FreeFlyer) {  // the axis as written, not renormalised
      JointModelTpl<double> j = JointModelTpl<double>::make(type, axis);
      j.idx_q = m.joints[id].idx_q;
      j.idx_v = m.joints[id].idx_v;
      m.joints[id] = j;
    }
  }
  const int nf = r.field("the frame count").get_int(1, 1 << 20);
  m.frames.clear();
  for (int k = 0; k < nf; ++k) {
    r.field("frame " + std::to_string(k));
    FrameTpl<double> f;
    f.name = r.get_string();
    f.parent_joint = r.get_int(0, m.njoints - 1);
    f.parent_frame = r.get_int(0, nf - 1);
    f.placement = get_se3(r);
    f.type = static_cast<FrameType>(r.get_int(0, static_cast<int>(FrameType::Operational)));
    m.frames.push_back(f);
  }
  m.lower_position_limit = get_sized(r, m.nq, "lower_position_limit");
  m.upper_position_limit = get_sized(r, m.nq, "upper_position_limit");
  m.velocity_limit = get_sized(r, m.nv, "velocity_limit");
  m.effort_limit = get_sized(r, m.nv, "effort_limit");
  m.damping = get_sized(r, m.nv, "damping");
  m.friction = get_sized(r, m.nv, "friction");
  m.armature = get_sized(r, m.nv, "armature");
  m.warnings = r.field("the warnings").get_strings();
  r.field("the end").finish();
  return m;
}

// ---- CompliantModel, SmallDeformationModel -----------------------------------------------------

std::string to_archive(const CompliantModel& cm) {
  ArchiveWriter w("CompliantModel", kVersion);
  w.put(to_archive(cm.rigid));
  for (int i = 1; i < cm.rigid.njoints; ++i) {
    w.put(static_cast<bool>(cm.compliant[i]));
    if (cm.compliant[i]) put(w, cm.params[i]);
  }
  return w.text();
}

CompliantModel compliant_model_from_archive(const std::string& text) {
  ArchiveReader r(text, "CompliantModel", kVersion);
  const Model rigid = model_from_archive(r.field("the rigid model").get_string());
  std::vector<bool> compliant(static_cast<std::size_t>(rigid.njoints), false);
  std::vector<CompliantJointParams> params(static_cast<std::size_t>(rigid.njoints));
  for (int i = 1; i < rigid.njoints; ++i) {
    r.field("joint '" + rigid.names[i] + "'");
    compliant[i] = r.get_bool();
    if (compliant[i]) params[i] = get_params(r);
  }
  r.field("the end").finish();
  return CompliantModel(rigid, compliant, params);
}

std::string to_archive(const SmallDeformationModel& sm) {
  return wrapped("SmallDeformationModel", to_archive(sm.compliant));
}

SmallDeformationModel small_deformation_model_from_archive(const std::string& text) {
  return SmallDeformationModel(compliant_model_from_archive(unwrapped(text, "SmallDeformationModel", "the compliant model")));
}

// ---- ClosedLinkModel, RigidLoopModel -----------------------------------------------------------

std::string to_archive(const ClosedLinkModel& g) {
  ArchiveWriter w("ClosedLinkModel", kVersion);
  w.put(g.name);
  w.put(g.gravity);
  w.put(g.nlinks());
  for (int i = 1; i <= g.nlinks(); ++i) {
    w.put(g.links[i].name);
    w.put(g.links[i].mass);
    w.put(g.com(i));
    w.put(g.links[i].inertia);
  }
  w.put(g.njoints());
  for (const auto& j : g.joints) {
    w.put(j.name);
    w.put(j.ir);
    w.put(j.it);
    put(w, j.frame_ir);  // in the centre-of-mass frames (as stored)
    put(w, j.frame_it);
    w.put(j.axis);
    put(w, j.params);
  }
  w.put(static_cast<int>(g.frames.size()));
  for (const auto& f : g.frames) {
    w.put(f.name);
    w.put(f.link);
    put(w, f.placement);
  }
  return w.text();
}

ClosedLinkModel closed_link_model_from_archive(const std::string& text) {
  ArchiveReader r(text, "ClosedLinkModel", kVersion);
  ClosedLinkModel g;
  g.name = r.field("the name").get_string();
  r.field("the gravity").get(g.gravity);
  const int L = r.field("the link count").get_int(0, 1 << 20);
  for (int i = 1; i <= L; ++i) {
    r.field("link " + std::to_string(i));
    const std::string name = r.get_string();
    const double mass = r.get_double();
    const auto com = r.get_fixed<3, 1>();
    const auto inertia = r.get_fixed<3, 3>();
    g.add_link(name, mass, com, inertia);
  }
  // the placements are stored in the centre-of-mass frames: add_joint and add_frame take them in
  // the links' own frames (for their checks), and the stored bits are put back after
  auto link_frame = [&g](int link, SE3 X) {
    X.p += g.com(link);
    return X;
  };
  const int nj = r.field("the joint count").get_int(0, 1 << 20);
  for (int k = 0; k < nj; ++k) {
    r.field("joint " + std::to_string(k));
    const std::string name = r.get_string();
    const int ir = r.get_int(0, L), it = r.get_int(0, L);
    const SE3 fir = get_se3(r), fit = get_se3(r);
    const auto axis = r.get_fixed<3, 1>();
    const CompliantJointParams params = get_params(r);
    const int j = g.add_joint(name, ir, it, link_frame(ir, fir), link_frame(it, fit), params, axis);
    g.joints[j].frame_ir = fir;
    g.joints[j].frame_it = fit;
    g.joints[j].axis = axis;
    g.joints[j].update_constants();
  }
  const int nf = r.field("the frame count").get_int(0, 1 << 20);
  for (int k = 0; k < nf; ++k) {
    r.field("frame " + std::to_string(k));
    const std::string name = r.get_string();
    const int link = r.get_int(0, L);
    const SE3 X = get_se3(r);
    const int f = g.add_frame(name, link, link_frame(link, X));
    g.frames[f].placement = X;
  }
  r.field("the end").finish();
  g.validate();
  return g;
}

std::string to_archive(const RigidLoopModel& m) { return wrapped("RigidLoopModel", to_archive(m.graph)); }

RigidLoopModel rigid_loop_model_from_archive(const std::string& text) {
  return RigidLoopModel(closed_link_model_from_archive(unwrapped(text, "RigidLoopModel", "the closed-link model")));
}

// ---- DhRobot, DhCompliance --------------------------------------------------------------------

std::string to_archive(const DhRobot& robot) {
  ArchiveWriter w("DhRobot", kVersion);
  w.put(static_cast<int>(robot.convention));
  w.put(robot.nrows());
  for (const auto& row : robot.rows) {
    for (double x : {row.theta_offset, row.d, row.a, row.alpha, row.beta}) w.put(x);
    w.put(row.fixed);
  }
  put(w, robot.base);
  put(w, robot.tool);
  return w.text();
}

DhRobot dh_robot_from_archive(const std::string& text) {
  ArchiveReader r(text, "DhRobot", kVersion);
  const auto convention = static_cast<DhConvention>(r.field("the convention").get_int(0, 1));
  std::vector<DhRow> rows(static_cast<std::size_t>(r.field("the row count").get_int(0, 1 << 20)));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    r.field("row " + std::to_string(k + 1));
    for (double* x : {&rows[k].theta_offset, &rows[k].d, &rows[k].a, &rows[k].alpha, &rows[k].beta})
      *x = r.get_double();
    rows[k].fixed = r.get_bool();
  }
  const SE3 base = get_se3(r.field("the base")), tool = get_se3(r.field("the tool"));
  r.field("the end").finish();
  return DhRobot(rows, convention, base, tool);
}

std::string to_archive(const DhCompliance& c) {
  ArchiveWriter w("DhCompliance", kVersion);
  w.put(static_cast<int>(c.inertias.size()));
  for (const auto& I : c.inertias) put(w, I);
  put(w, c.payload);
  w.put_vector(c.axial_stiffness);
  w.put_vector(c.tilt_stiffness);
  w.put(c.translational_stiffness);
  w.put(c.gravity);
  w.put(c.gear_ratio);
  w.put(c.rotor_inertia);
  return w.text();
}

DhCompliance dh_compliance_from_archive(const std::string& text) {
  ArchiveReader r(text, "DhCompliance", kVersion);
  DhCompliance c;
  c.inertias.resize(static_cast<std::size_t>(r.field("the inertia count").get_int(0, 1 << 20)));
  for (auto& I : c.inertias) I = get_inertia(r.field("the inertias"));
  c.payload = get_inertia(r.field("the payload"));
  c.axial_stiffness = r.field("the axial stiffness").get_vector();
  c.tilt_stiffness = r.field("the tilt stiffness").get_vector();
  c.translational_stiffness = r.field("the translational stiffness").get_double();
  r.field("the gravity").get(c.gravity);
  c.gear_ratio = r.field("the gear ratio").get_double();
  c.rotor_inertia = r.field("the rotor inertia").get_double();
  r.field("the end").finish();
  return c;
}

}  // namespace flexdyn
