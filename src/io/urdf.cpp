// URDF loading: XML checked with TinyXML (for line numbers), robot parsed
// with urdfdom (whose console_bridge messages are captured into our errors),
// then converted to a Model with Pinocchio's joint order and conventions.
#include "flexdyn/io/urdf.hpp"

#include <console_bridge/console.h>
#include <sys/stat.h>
#include <tinyxml.h>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

namespace flexdyn {
namespace {

/// Collects what urdfdom logs while it parses (it reports errors by logging and returning null).
class CapturedLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) lines.push_back(text);
  }
  std::vector<std::string> lines;  ///< error-level messages
};

std::mutex& console_mutex() {
  static std::mutex m;
  return m;
}

/// Line numbers of the <link> and <joint> elements, by name.
struct XmlLines {
  std::map<std::string, int> link, joint;
};

class UrdfBuilder {
 public:
  UrdfBuilder(const std::string& source, const XmlLines& lines) : source_(source), lines_(lines) {}

  [[noreturn]] void fail_link(const std::string& link, const std::string& what) const {
    throw UrdfError(where("link", link, lines_.link) + ": " + what);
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
    }
    append_link_inertia(model, *root, root_joint, SE3());
    const int root_frame = add_frame(model, root->name, root_joint, 0, SE3(), FrameType::Body);
    for (const auto& child : root->child_links) visit(model, *child, root_joint, root_frame, SE3());
    check_massless_bodies(model, urdf);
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

  /// The link's inertia in its own frame, after checking it is physical. A link moved by a
  /// joint needs a positive-definite rotational inertia; others may be point masses or empty.
  Inertia link_inertia(const urdf::Link& link, bool moving) const {
    const urdf::Inertial& in = *link.inertial;
    const double values[] = {in.mass, in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz};
    for (double x : values)
      if (!std::isfinite(x)) fail_link(link.name, "inertial has a non-finite value");
    if (in.mass < 0) fail_link(link.name, "negative mass " + std::to_string(in.mass) + " kg");
    Matrix3<double> I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Matrix3<double>>(I).eigenvalues();
    const double scale = std::max(1e-300, ev.cwiseAbs().maxCoeff());
    const double tol = 1e-9 * scale;
    std::ostringstream evs;
    evs << "(principal moments " << ev[0] << ", " << ev[1] << ", " << ev[2] << " kg m^2)";
    if (moving && !(ev[0] > 0))
      fail_link(link.name, "rotational inertia of a link moved by joint '" + link.parent_joint->name +
                               "' must be positive definite " + evs.str());
    if (ev[0] < -tol) fail_link(link.name, "rotational inertia is not positive semi-definite " + evs.str());
    if (ev[0] + ev[1] < ev[2] - tol)
      fail_link(link.name, "rotational inertia violates the triangle inequality I1 + I2 >= I3 " + evs.str());
    const SE3 X = to_se3(in.origin);
    return Inertia(in.mass, X.p, X.R * I * X.R.transpose());
  }

  void append_link_inertia(Model& model, const urdf::Link& link, int joint, const SE3& placement,
                           bool moving = false) {
    if (!link.inertial) {
      if (moving)
        fail_link(link.name, "has no <inertial>, but joint '" + link.parent_joint->name +
                                 "' moves it (give it a mass and an inertia)");
      return;
    }
    model.append_body(joint, link_inertia(link, moving), placement);
  }

  void visit(Model& model, const urdf::Link& link, int parent_joint, int parent_frame,
             const SE3& parent_link_placement) {
    const urdf::Joint& uj = *link.parent_joint;
    const SE3 placement = parent_link_placement * to_se3(uj.parent_to_joint_origin_transform);
    const Vector3<double> axis(uj.axis.x, uj.axis.y, uj.axis.z);
    int joint = parent_joint;
    SE3 link_placement = placement;
    int frame = 0;
    switch (uj.type) {
      case urdf::Joint::FIXED:
        frame = add_frame(model, uj.name, parent_joint, parent_frame, placement, FrameType::FixedJoint);
        append_link_inertia(model, link, parent_joint, placement);
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
      case urdf::Joint::PRISMATIC:
      case urdf::Joint::FLOATING: {
        const JointType type = uj.type == urdf::Joint::REVOLUTE     ? JointType::Revolute
                               : uj.type == urdf::Joint::CONTINUOUS ? JointType::RevoluteUnbounded
                               : uj.type == urdf::Joint::PRISMATIC  ? JointType::Prismatic
                                                                    : JointType::FreeFlyer;
        if (type != JointType::FreeFlyer && !(axis.norm() > 1e-12))
          fail_joint(uj.name, "joint axis is zero");
        joint = model.add_joint(parent_joint, JointModelTpl<double>::make(type, axis.normalized()),
                                placement, uj.name);
        moving_link_[joint] = link.name;
        const auto& jm = model.joints[joint];
        if (uj.limits && type != JointType::FreeFlyer) {
          if (type != JointType::RevoluteUnbounded) {
            model.lower_position_limit[jm.idx_q] = uj.limits->lower;
            model.upper_position_limit[jm.idx_q] = uj.limits->upper;
          }
          model.velocity_limit[jm.idx_v] = uj.limits->velocity;
          model.effort_limit[jm.idx_v] = uj.limits->effort;
        }
        if (uj.dynamics && type != JointType::FreeFlyer) {
          model.damping[jm.idx_v] = uj.dynamics->damping;
          model.friction[jm.idx_v] = uj.dynamics->friction;
        }
        frame = model.nframes() - 1;  // the joint frame add_joint created
        model.frames[frame].parent_frame = parent_frame;
        if (uj.limits && type != JointType::RevoluteUnbounded && type != JointType::FreeFlyer &&
            uj.limits->lower > uj.limits->upper)
          fail_joint(uj.name, "<limit> lower = " + std::to_string(uj.limits->lower) + " exceeds upper = " +
                                  std::to_string(uj.limits->upper));
        link_placement = SE3();
        append_link_inertia(model, link, joint, SE3(), true);
        break;
      }
      case urdf::Joint::PLANAR:
        fail_joint(uj.name, "planar joints are not supported");
      default:
        fail_joint(uj.name, "unknown joint type");
    }
    const int body_frame = add_frame(model, link.name, joint, frame, link_placement, FrameType::Body);
    for (const auto& child : link.child_links) visit(model, *child, joint, body_frame, link_placement);
  }

  /// A moving joint whose subtree carries no mass makes the mass matrix singular.
  void check_massless_bodies(const Model& model, const urdf::ModelInterface&) const {
    std::vector<double> subtree(static_cast<std::size_t>(model.njoints), 0.0);
    for (int i = model.njoints - 1; i > 0; --i) {
      subtree[i] += model.inertias[i].mass;
      subtree[model.parents[i]] += subtree[i];
    }
    for (int i = 1; i < model.njoints; ++i) {
      if (subtree[i] > 0) continue;
      const std::string link = moving_link_.count(i) ? moving_link_.at(i) : model.names[i];
      fail_link(link, "has zero mass, nor does anything it carries, but joint '" + model.names[i] +
                          "' moves it: the mass matrix would be singular");
    }
  }

  std::string source_;
  const XmlLines& lines_;
  std::map<int, std::string> moving_link_;
};

XmlLines check_xml(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    std::ostringstream os;
    os << source << ":" << doc.ErrorRow() << ":" << doc.ErrorCol() << ": malformed XML: " << doc.ErrorDesc();
    throw UrdfError(os.str());
  }
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw UrdfError(source + ": not a URDF file (no <robot> element)");
  XmlLines lines;
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link"))
    if (const char* n = e->Attribute("name")) lines.link[n] = e->Row();
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint"))
    if (const char* n = e->Attribute("name")) lines.joint[n] = e->Row();
  return lines;
}

/// The first element urdfdom names ("Joint [x]", "link [y]") locates the error in the file.
std::string describe_urdfdom_failure(const std::string& source, const XmlLines& lines,
                                     const std::vector<std::string>& log) {
  static const std::regex named(R"((joint|link)s? \[([^\]]+)\])", std::regex::icase);
  std::string where = source;
  for (const auto& l : log) {
    std::smatch m;
    if (!std::regex_search(l, m, named)) continue;
    const bool is_joint = std::tolower(static_cast<unsigned char>(m[1].str()[0])) == 'j';
    const auto& map = is_joint ? lines.joint : lines.link;
    const auto it = map.find(m[2].str());
    where += (it != map.end() ? ":" + std::to_string(it->second) : std::string()) + ": " +
             (is_joint ? "joint '" : "link '") + m[2].str() + "'";
    break;
  }
  std::string details;
  for (const auto& l : log) details += (details.empty() ? ": " : "; ") + l;
  return where + ": invalid URDF" + details;
}

}  // namespace

Model load_urdf_string(const std::string& xml, bool floating_base, const std::string& source) {
  const XmlLines lines = check_xml(xml, source);
  urdf::ModelInterfaceSharedPtr parsed;
  std::vector<std::string> log;
  {
    std::lock_guard<std::mutex> lock(console_mutex());
    CapturedLog capture;
    console_bridge::useOutputHandler(&capture);
    try {
      parsed = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      capture.lines.push_back(e.what());
    }
    console_bridge::restorePreviousOutputHandler();
    log = capture.lines;
  }
  // urdfdom may log an error (e.g. an unparsable <inertial>) and still return a model
  if (!parsed || !log.empty()) throw UrdfError(describe_urdfdom_failure(source, lines, log));
  UrdfBuilder builder(source, lines);
  try {
    return builder.build(*parsed, floating_base);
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

Model load_urdf(const std::string& path, bool floating_base) {
  return load_urdf_string(read_urdf_file(path), floating_base, path);
}

}  // namespace flexdyn
