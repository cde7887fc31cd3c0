// URDF loading: the XML checked and parsed (urdf_xml.hpp), then the robot
// converted to a Model with Pinocchio's joint order and conventions.
#include "flexdyn/io/urdf.hpp"

#include <sys/stat.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <urdf_model/model.h>

#include "inertia_checks.hpp"
#include "urdf_xml.hpp"

#include "flexdyn/model/configuration.hpp"
#include "flexdyn/model/joint_motion.hpp"
#include "flexdyn/spatial/direction.hpp"

namespace flexdyn {
namespace {

using namespace urdf_inertia;
using detail::check_xml;
using detail::ParsedUrdf;
using detail::XmlLines;

class UrdfBuilder {
 public:
  UrdfBuilder(const std::string& source, const XmlLines& lines, const UrdfOptions& options)
      : source_(source), lines_(lines), options_(options) {}

  [[noreturn]] void fail_link(const std::string& link, const std::string& what) const {
    throw UrdfError(where("link", link, lines_.link) + ": " + what);
  }
  void warn_link(const std::string& link, const std::string& what) {
    warnings_.push_back(where("link", link, lines_.link) + ": " + what);
  }
  [[noreturn]] void fail_joint(const std::string& joint, const std::string& what) const {
    throw UrdfError(where("joint", joint, lines_.joint) + ": " + what);
  }

  Model build(const urdf::ModelInterface& urdf, bool floating_base) {
    Model model;
    model.name = urdf.getName();
    const urdf::LinkConstSharedPtr root = urdf.getRoot();
    if (!root) throw UrdfError(source_ + ": the robot has no root link");
    int root_joint = 0;
    if (floating_base) {
      root_joint = model.add_joint(0, JointModelTpl<double>::make(JointType::FreeFlyer, Vector3<double>::UnitZ()),
                                   SE3(), "root_joint");
      moving_link_[root_joint] = root->name;
    }
    append_link_inertia(model, *root, root_joint, SE3());
    const int root_frame = add_frame(model, root->name, root_joint, 0, SE3(), FrameType::Body);
    add_subtree(model, *root, root_joint, root_frame);
    check_articulated_inertias(model);
    model.warnings = warnings_;
    return model;
  }

 private:
  std::string where(const char* kind, const std::string& name, const std::map<std::string, int>& m) const {
    std::ostringstream os;
    os << source_;
    const auto it = m.find(name);
    if (it != m.end()) os << ":" << it->second;
    os << ": " << kind << " '" << name << "'";
    return os.str();
  }

  static SE3 to_se3(const urdf::Pose& pose) {
    double qx, qy, qz, qw;
    pose.rotation.getQuaternion(qx, qy, qz, qw);
    Eigen::Quaterniond quat(qw, qx, qy, qz);
    quat.normalize();
    return SE3(quat.toRotationMatrix(),
               Vector3<double>(pose.position.x, pose.position.y, pose.position.z));
  }

  static int add_frame(Model& model, const std::string& name, int joint, int parent_frame,
                       const SE3& placement, FrameType type) {
    FrameTpl<double> f;
    f.name = name;
    f.parent_joint = joint;
    f.parent_frame = parent_frame;
    f.placement = placement;
    f.type = type;
    return model.add_frame(f);
  }

  /// The link's inertia in its own frame. Non-finite values and negative masses are errors;
  /// a physically inconsistent inertia is a warning (an error when strict), repaired on request.
  Inertia link_inertia(const urdf::Link& link) {
    const urdf::Inertial& in = *link.inertial;
    const double values[] = {in.mass, in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz};
    for (double x : values)
      if (!std::isfinite(x)) fail_link(link.name, "inertial has a non-finite value");
    if (in.mass < 0) fail_link(link.name, "negative mass " + std::to_string(in.mass) + " kg");
    Matrix3<double> I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Principal p(I);
    const Vector3<double>& ev = p.moments;
    const double tol = round_off(ev, in.mass);
    std::string problem;
    bool repairable = true;
    if (ev[0] < -tol) {
      problem = "rotational inertia is not positive semi-definite";
      not_psd_links_.insert(link.name);
    } else if (ev[0] + ev[1] < ev[2] - tol) {
      problem = "rotational inertia violates the triangle inequality I1 + I2 >= I3";
    } else if (in.mass == 0 && ev[2] > tol) {
      problem = "has zero mass but a rotational inertia, which a body without mass cannot have";
      repairable = false;
    }
    if (!problem.empty()) {
      const std::string what = problem + " " + moments_text(ev);
      if (options_.strict) fail_link(link.name, what + "; strict loading refuses physically inconsistent inertias");
      if (options_.repair == InertiaRepair::Clamp && repairable) {
        I = clamp_second_moments(p);
        not_psd_links_.erase(link.name);
        warn_link(link.name, what + "; repaired (clamp) to " + moments_text(Principal(I).moments));
      } else {
        warn_link(link.name, what + "; kept as written");
      }
    }
    const SE3 X = to_se3(in.origin);
    return Inertia(in.mass, X.p, X.R * I * X.R.transpose());
  }

  /// Attaches the link's inertia (if any) to the body of `joint`, and remembers what the link is.
  void append_link_inertia(Model& model, const urdf::Link& link, int joint, const SE3& placement) {
    body_links_[joint].push_back(link.name);
    if (!link.inertial) {
      link_text_[link.name] = "has no <inertial>";
      return;
    }
    const Inertia Y = link_inertia(link);
    std::ostringstream os;
    if (is_zero(Y)) {
      os << "has zero mass and no rotational inertia";
    } else {
      os << "has mass " << Y.mass << " kg and " << moments_list(Principal(Y.I_c).moments);
      inertial_links_.insert(link.name);
    }
    link_text_[link.name] = os.str();
    model.append_body(joint, Y, placement);
  }

  /// Where a link hangs in the model: the joint whose body it joins, the frame of its parent link,
  /// and the placement of its parent link's frame in that joint's frame.
  struct Parent {
    const urdf::Link* link;
    int joint, frame;
    SE3 link_placement;
  };

  /// Adds the links below `root` depth first (children in file order), with an explicit stack:
  /// a chain of any length loads without deep recursion.
  void add_subtree(Model& model, const urdf::Link& root, int root_joint, int root_frame) {
    std::vector<Parent> stack;
    auto push_children = [&stack](const urdf::Link& l, int joint, int frame, const SE3& placement) {
      for (auto c = l.child_links.rbegin(); c != l.child_links.rend(); ++c)
        stack.push_back(Parent{c->get(), joint, frame, placement});
    };
    push_children(root, root_joint, root_frame, SE3());
    std::set<const urdf::Link*> seen{&root};
    while (!stack.empty()) {
      const Parent p = stack.back();
      stack.pop_back();
      if (!seen.insert(p.link).second)  // the XML check refuses two parents; this guards the walk itself
        fail_link(p.link->name, "is reached twice from the root link: the joints form a cycle");
      SE3 placement;
      const auto [joint, frame] = add_link(model, *p.link, p.joint, p.frame, p.link_placement, placement);
      push_children(*p.link, joint, frame, placement);
    }
  }

  /// Adds one link and the joint above it; returns its joint and body frame, and sets the
  /// placement of its frame in that joint's frame.
  std::pair<int, int> add_link(Model& model, const urdf::Link& link, int parent_joint, int parent_frame,
                               const SE3& parent_link_placement, SE3& link_placement) {
    const urdf::Joint& uj = *link.parent_joint;
    const SE3 placement = parent_link_placement * to_se3(uj.parent_to_joint_origin_transform);
    const Vector3<double> axis(uj.axis.x, uj.axis.y, uj.axis.z);
    int joint = parent_joint;
    link_placement = placement;
    int frame = 0;
    switch (uj.type) {
      case urdf::Joint::FIXED:
        frame = add_frame(model, uj.name, parent_joint, parent_frame, placement, FrameType::FixedJoint);
        append_link_inertia(model, link, parent_joint, placement);
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
      case urdf::Joint::PRISMATIC:
      case urdf::Joint::PLANAR:
      case urdf::Joint::FLOATING: {
        const JointType type = uj.type == urdf::Joint::REVOLUTE     ? JointType::Revolute
                               : uj.type == urdf::Joint::CONTINUOUS ? JointType::RevoluteUnbounded
                               : uj.type == urdf::Joint::PRISMATIC  ? JointType::Prismatic
                               : uj.type == urdf::Joint::PLANAR     ? JointType::Planar
                                                                    : JointType::FreeFlyer;
        // a planar joint moves in the plane normal to its axis; its limits and dynamics (one value
        // each, for three coordinates) are not read
        const bool one_dof = type != JointType::FreeFlyer && type != JointType::Planar;
        Vector3<double> unit = Vector3<double>::UnitZ();  // a free flyer has no axis
        if (type != JointType::FreeFlyer && !unit_direction(axis, unit))
          fail_joint(uj.name, "joint axis is zero");
        joint = model.add_joint(parent_joint, JointModelTpl<double>::make(type, unit),
                                placement, uj.name);
        moving_link_[joint] = link.name;
        const auto& jm = model.joints[joint];
        if (uj.limits && one_dof) {
          if (type != JointType::RevoluteUnbounded) {
            model.lower_position_limit[jm.idx_q] = uj.limits->lower;
            model.upper_position_limit[jm.idx_q] = uj.limits->upper;
          }
          model.velocity_limit[jm.idx_v] = uj.limits->velocity;
          model.effort_limit[jm.idx_v] = uj.limits->effort;
        }
        if (uj.dynamics && one_dof) {
          model.damping[jm.idx_v] = uj.dynamics->damping;
          model.friction[jm.idx_v] = uj.dynamics->friction;
        }
        frame = model.nframes() - 1;  // the joint frame add_joint created
        model.frames[frame].parent_frame = parent_frame;
        if (uj.limits && type != JointType::RevoluteUnbounded && one_dof &&
            uj.limits->lower > uj.limits->upper)
          fail_joint(uj.name, "<limit> lower = " + std::to_string(uj.limits->lower) + " exceeds upper = " +
                                  std::to_string(uj.limits->upper));
        link_placement = SE3();
        append_link_inertia(model, link, joint, SE3());
        break;
      }
      default:
        fail_joint(uj.name, "unknown joint type");
    }
    const int body_frame = add_frame(model, link.name, joint, frame, link_placement, FrameType::Body);
    return {joint, body_frame};
  }

  /// Whether any joint below each joint (not the joint itself) carries mass or inertia: one pass
  /// from the leaves, since every parent precedes its children.
  static std::vector<bool> subtree_has_mass(const Model& model) {
    std::vector<bool> below(static_cast<std::size_t>(model.njoints), false);
    for (int k = model.njoints - 1; k > 0; --k)
      if (below[k] || !is_zero(model.inertias[k])) below[model.parents[k]] = true;
    return below;
  }

  /// What is wrong about singular joint s, starting with its link's inertia (without the location).
  std::string describe_singular(const Model& model, const Singular& s, const std::vector<bool>& carries_mass) const {
    const int i = s.joint;
    const std::string& link = moving_link_.at(i);
    const std::string& joint = model.names[i];
    if (s.round_off && !s.negative) {
      std::ostringstream os;
      os.precision(3);
      const bool ff = model.joints[i].type == JointType::FreeFlyer;
      os << link_text_.at(link) << ": the articulated-body inertia about joint '" << joint << "' is ";
      if (s.pivot < kMinPositiveInertia)
        os << "tiny (" << (ff ? "a Cholesky pivot of " : "D = ") << s.pivot << ", below " << kMinPositiveInertia
           << " kg m^2 or kg: its reciprocal overflows double precision)";
      else
        os << (ff ? "nearly singular (a Cholesky pivot of " : "nearly zero (D = ") << s.pivot << " against a size of "
           << s.size << " of the inertia it moves, below what double precision resolves: the inertias of its bodies "
           << "span too many orders of magnitude)";
      os << ", so the mass matrix is singular about joint '" << joint
         << "' to round-off; forward dynamics (aba) is undefined there";
      return os.str();
    }
    if (s.negative)
      return link_text_.at(link) + ": the articulated-body inertia about joint '" + joint +
             "' is negative (the inertias of the bodies it moves make the kinetic energy of its motion negative), "
             "so the mass matrix is not positive definite about joint '" + joint +
             "'; forward dynamics (aba) is undefined there";
    bool carries = carries_mass[i];
    for (const auto& l : body_links_.at(i))
      if (l != link && inertial_links_.count(l)) carries = true;
    const bool own = inertial_links_.count(link) > 0;
    const char* what_it_carries = carries ? ", and what it carries does not make up for it"
                                  : own   ? ", and carries nothing"
                                          : ", nor does anything it carries";
    return link_text_.at(link) + what_it_carries + ": joint '" + joint +
           "' moves no mass or inertia that its own motion could act on, so the mass matrix is singular about "
           "joint '" + joint + "'; forward dynamics (aba) is undefined there";
  }

  /// Joints about which the mass matrix is singular or indefinite (the articulated-body inertia is
  /// not positive definite) at every configuration checked: aba cannot run there (it raises
  /// ModelError), the other algorithms can. Each is a warning (strict: an error naming the first);
  /// InertiaRepair::Clamp gives the body of each a solid sphere of kSphereMass, kSphereRadius at the
  /// joint. Then, bodies moved by a joint whose rotational inertia is not positive semi-definite
  /// (their links are already warned about) are warnings too, saying whether the mass matrix stays
  /// positive definite about the joint.
  void check_articulated_inertias(Model& model) {
    std::vector<Singular> bad = singular_everywhere(model);
    const std::vector<bool> carries_mass = subtree_has_mass(model);
    const auto free_flyer = std::find_if(bad.begin(), bad.end(), [&model](const Singular& s) {
      return model.joints[s.joint].type == JointType::FreeFlyer;
    });
    if (free_flyer != bad.end() && options_.repair != InertiaRepair::Clamp) {
      const int i = free_flyer->joint;
      fail_link(moving_link_.at(i),
                link_text_.at(moving_link_.at(i)) + ": the articulated-body inertia of the free-flying joint '" +
                    model.names[i] + "' is " + (free_flyer->negative ? "not positive definite" : "singular") +
                    " (the link, the links fixed to it and what its joints carry cannot resist every motion of a " +
                    "free body), so the robot cannot be simulated with a floating base: give the root link an " +
                    "<inertial>, load it with a fixed base, or repair (InertiaRepair::Clamp, Python " +
                    "repair=\"clamp\") to give it a small inertia");
    }
    if (options_.strict && !bad.empty()) {
      std::string what = describe_singular(model, bad.front(), carries_mass);
      if (bad.size() > 1) {
        what += " (singular about " + std::to_string(bad.size()) + " joints in all:";
        for (std::size_t k = 1; k < bad.size() && k <= 6; ++k) what += " '" + model.names[bad[k].joint] + "'";
        what += bad.size() > 7 ? " ...)" : ")";
      }
      fail_link(moving_link_.at(bad.front().joint),
                what + "; strict loading refuses a mass matrix that is not positive definite");
    }
    std::vector<std::string> texts;  // as written, for the warnings
    for (const Singular& s : bad) texts.push_back(describe_singular(model, s, carries_mass));
    std::set<int> repaired;
    if (options_.repair == InertiaRepair::Clamp) {
      // adding mass never lowers an articulated inertia, so no other joint becomes singular (it may
      // make a tiny one round-off against a larger size: reported below with the others)
      for (const Singular& s : bad) {
        model.append_body(s.joint, Inertia(kSphereMass, Vector3<double>::Zero(),
                                           Matrix3<double>::Identity() * kSphereInertia));
        repaired.insert(s.joint);
      }
      const std::vector<Singular> todo = singular_everywhere(model);
      std::set<int> still;
      for (const Singular& s : todo) still.insert(s.joint);
      const std::size_t n_repaired = bad.size();
      for (const Singular& s : todo)
        if (!repaired.count(s.joint)) {
          bad.push_back(s);
          texts.push_back(describe_singular(model, s, carries_mass));
        }
      for (std::size_t k = 0; k < n_repaired; ++k) {
        const int i = bad[k].joint;
        std::ostringstream os;
        if (still.count(i))
          os << "; repair (clamp) added a solid sphere of " << kSphereMass << " kg and radius " << kSphereRadius
             << " m at the joint and could not make the mass matrix regular there";
        else
          os << "; repaired (clamp): the body of joint '" << model.names[i] << "' got a solid sphere of " << kSphereMass
             << " kg and radius " << kSphereRadius << " m centred at the joint (" << kSphereInertia
             << " kg m^2 about every axis through it), so aba is defined there; the dynamics change slightly";
        texts[k] += os.str();
      }
    }
    const std::string hint =
        " (aba raises ModelError; RNEA, CRBA, kinematics and Jacobians work); load with repair "
        "(InertiaRepair::Clamp, Python repair=\"clamp\") to make the inertias consistent and give the body of "
        "the joint a tiny inertia";
    for (std::size_t k = 0; k < bad.size(); ++k)  // in joint order
      warn_link(moving_link_.at(bad[k].joint), texts[k] + (repaired.count(bad[k].joint) ? "" : hint));
    warn_bodies(model, bad);
  }

  /// A body moved by a joint (its link and the links fixed to it) whose rotational inertia is not
  /// positive semi-definite beyond round-off: its own kinetic energy would be negative for some
  /// motions. What counts is the mass matrix, which the rest of the body's subtree and the body's
  /// mass away from the joint may keep positive definite: a warning either way, saying which.
  void warn_bodies(const Model& model, const std::vector<Singular>& bad) {
    for (int i = 1; i < model.njoints; ++i) {
      const Inertia& Y = model.inertias[i];
      const Vector3<double> ev = Principal(Y.I_c).moments;
      if (!(ev[0] < -round_off(ev, Y.mass))) continue;
      std::string link = moving_link_.at(i);
      for (const auto& l : body_links_.at(i))
        if (not_psd_links_.count(l)) { link = l; break; }
      const std::string& joint = model.names[i];
      const bool regular =
          std::none_of(bad.begin(), bad.end(), [&](const Singular& s) { return s.joint == i; });
      const std::string what =
          "the body that joint '" + joint + "' moves (this link and the links fixed to it) has a rotational inertia " +
          "that is not positive semi-definite " + moments_text(ev) +
          ": on its own its kinetic energy would be negative for some motions; " +
          (regular ? "the mass matrix stays positive definite about joint '" + joint +
                         "' (the mass away from the joint and the bodies it carries make up for it), so the "
                         "algorithms handle it"
                   : std::string("the mass matrix is not positive definite about joint '") + joint + "'") +
          "; kept as written (repair (InertiaRepair::Clamp, Python repair=\"clamp\") makes the link consistent)";
      if (options_.strict) fail_link(link, what + "; strict loading refuses physically inconsistent inertias");
      warn_link(link, what);
    }
  }

  std::string source_;
  const XmlLines& lines_;
  UrdfOptions options_;
  std::vector<std::string> warnings_;
  std::map<int, std::string> moving_link_;               ///< the link a moving joint moves, by joint
  std::map<int, std::vector<std::string>> body_links_;   ///< the links of each joint's body
  std::map<std::string, std::string> link_text_;         ///< "has no <inertial>", "has mass ...", by link
  std::set<std::string> not_psd_links_;                  ///< links left with a non-PSD inertia
  std::set<std::string> inertial_links_;                 ///< links with a mass or a rotational inertia
};

}  // namespace

InertiaRepair inertia_repair_from_name(const std::string& name) {
  if (name == "none") return InertiaRepair::None;
  if (name == "clamp") return InertiaRepair::Clamp;
  throw ArgumentError("unknown inertia repair '" + name + "' (choices: 'none', 'clamp')");
}

Model load_urdf_string(const std::string& xml, bool floating_base, const std::string& source,
                       const UrdfOptions& options) {
  const XmlLines lines = check_xml(xml, source);
  const ParsedUrdf parsed(xml, source, lines);
  UrdfBuilder builder(source, lines, options);
  try {
    return builder.build(parsed.model(), floating_base);
  } catch (const UrdfError&) {
    throw;
  } catch (const ModelError& e) {
    throw UrdfError(source + ": " + e.what());
  }
}

std::string read_urdf_file(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw UrdfError(path + ": is a directory, not a URDF file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UrdfError(path + ": cannot open URDF file (" + std::strerror(errno) + ")");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Model load_urdf(const std::string& path, bool floating_base, const UrdfOptions& options) {
  return load_urdf_string(read_urdf_file(path), floating_base, path, options);
}

}  // namespace flexdyn
