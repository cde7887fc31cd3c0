// The closed-chain URDF extension (io/closed_link_urdf.hpp): the tree through
// load_urdf (urdfdom), then the graph: one link per moving body (fixed children
// merged), one joint per tree joint, plus the <flexdyn:loop_joint> elements.
#include "flexdyn/io/closed_link_urdf.hpp"

#include <tinyxml.h>

#include <Eigen/Geometry>
#include <map>

#include "compliance_reader.hpp"
#include "flexdyn/io/urdf.hpp"

namespace flexdyn {
namespace {

[[noreturn]] void fail(const std::string& source, const TiXmlElement* e, const std::string& what) {
  throw UrdfError(source + ":" + std::to_string(e ? e->Row() : 0) + ": " + what);
}

Eigen::Vector3d vec3(const std::string& source, const TiXmlElement* e, const char* attr, const Eigen::Vector3d& dflt) {
  const char* t = e ? e->Attribute(attr) : nullptr;
  if (!t) return dflt;
  std::istringstream is(t);
  Eigen::Vector3d v;
  std::string extra;
  if (!(is >> v[0] >> v[1] >> v[2]) || (is >> extra) || !v.allFinite())
    fail(source, e, std::string("<") + e->Value() + "> " + attr + "=\"" + t + "\" must be three finite numbers");
  return v;
}

/// <origin xyz rpy> (URDF: R = Rz(yaw) Ry(pitch) Rx(roll)).
SE3 pose(const std::string& source, const TiXmlElement* e) {
  const Eigen::Vector3d xyz = vec3(source, e, "xyz", Eigen::Vector3d::Zero());
  const Eigen::Vector3d rpy = vec3(source, e, "rpy", Eigen::Vector3d::Zero());
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return SE3(R, xyz);
}

struct Builder {
  const std::string& source;
  const Model& tree;
  ClosedLinkModel g;
  std::vector<int> link_of_joint;  // tree joint -> graph link

  /// Graph link and the placement of the named URDF link's frame in it.
  std::pair<int, SE3> link(const TiXmlElement* e, const std::string& who) const {
    const char* n = e ? e->Attribute("link") : nullptr;
    if (!n) fail(source, e, who + ": missing link=\"...\"");
    const auto it = body_frame.find(n);
    if (it == body_frame.end())
      fail(source, e, who + " references link '" + std::string(n) + "', which the robot does not have");
    const FrameTpl<double>& f = tree.frames[it->second];
    return {link_of_joint[f.parent_joint], f.placement};
  }

  std::map<std::string, int> body_frame;  // URDF link name -> its body frame in the tree
};

}  // namespace

ClosedLinkModel load_closed_link_urdf_string(const std::string& xml, const std::string& source) {
  const Model tree = load_urdf_string(xml, false, source);  // validates the XML and the tree
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  Builder b{source, tree, ClosedLinkModel(), std::vector<int>(static_cast<std::size_t>(tree.njoints), 0), {}};
  std::vector<std::string> link_name(tree.names);  // a joint's graph link is named after its URDF link
  for (int k = tree.nframes() - 1; k >= 0; --k) {  // backwards: the first body frame of each joint wins
    const FrameTpl<double>& f = tree.frames[k];
    if (f.type != FrameType::Body) continue;
    b.body_frame[f.name] = k;
    link_name[f.parent_joint] = f.name;
  }
  b.g.name = tree.name;
  b.g.gravity = tree.gravity.head<3>();
  std::map<std::string, const TiXmlElement*> joint_xml;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint"))
    if (const char* n = j->Attribute("name")) joint_xml[n] = j;
  try {
    for (int i = 1; i < tree.njoints; ++i) {
      const Inertia& I = tree.inertias[i];
      if (!(I.mass > 0))
        throw UrdfError(source + ":" + std::to_string(joint_xml[tree.names[i]]->Row()) + ": the body moved by joint '" +
                        tree.names[i] + "' has no mass (every link of a closed-chain model needs a positive mass)");
      b.link_of_joint[i] = b.g.add_link(link_name[i], I.mass, I.com, I.I_c);
    }
    for (int i = 1; i < tree.njoints; ++i) {
      const TiXmlElement* jx = joint_xml[tree.names[i]];
      const auto& jm = tree.joints[i];
      if (jm.type != JointType::Revolute && jm.type != JointType::RevoluteUnbounded)
        fail(source, jx, "joint '" + tree.names[i] + "': closed-chain models take revolute joints only (got " +
                             joint_type_name(jm.type) + ")");
      const TiXmlElement* comp = jx->FirstChildElement("flexdyn:compliance");
      if (!comp)
        fail(source, jx, "joint '" + tree.names[i] + "': every joint of a closed-chain model needs a "
                         "<flexdyn:compliance> element (its drive, and its springs for the compliant model)");
      const CompliantJointParams p = detail::ComplianceReader(source, tree.names[i], jx->Row()).read(comp);
      b.g.add_joint(tree.names[i], b.link_of_joint[tree.parents[i]], b.link_of_joint[i], tree.placements[i], SE3(), p,
                    jm.axis);
    }
    for (const TiXmlElement* e = robot->FirstChildElement("flexdyn:loop_joint"); e;
         e = e->NextSiblingElement("flexdyn:loop_joint")) {
      const char* n = e->Attribute("name");
      if (!n) fail(source, e, "<flexdyn:loop_joint> without a name");
      const std::string name = n;
      const std::string type = e->Attribute("type") ? e->Attribute("type") : "revolute";
      if (type != "revolute" && type != "continuous")
        fail(source, e, "loop joint '" + name + "': type must be revolute, got '" + type + "'");
      const auto a = b.link(e->FirstChildElement("parent"), "loop joint '" + name + "' <parent>");
      const auto c = b.link(e->FirstChildElement("child"), "loop joint '" + name + "' <child>");
      const TiXmlElement* comp = e->FirstChildElement("flexdyn:compliance");
      if (!comp) fail(source, e, "loop joint '" + name + "': needs a <flexdyn:compliance> element");
      const CompliantJointParams p = detail::ComplianceReader(source, name, e->Row()).read(comp);
      const Eigen::Vector3d axis = vec3(source, e->FirstChildElement("axis"), "xyz", Eigen::Vector3d::UnitZ());
      try {
        b.g.add_joint(name, a.first, c.first, a.second * pose(source, e->FirstChildElement("origin")),
                      c.second * pose(source, e->FirstChildElement("child_origin")), p, axis);
      } catch (const UrdfError&) {
        throw;
      } catch (const ModelError& err) {
        fail(source, e, err.what());
      }
    }
    for (const TiXmlElement* e = robot->FirstChildElement("flexdyn:frame"); e; e = e->NextSiblingElement("flexdyn:frame")) {
      const char* n = e->Attribute("name");
      if (!n) fail(source, e, "<flexdyn:frame> without a name");
      const auto l = b.link(e, std::string("frame '") + n + "'");
      b.g.add_frame(n, l.first, l.second * pose(source, e->FirstChildElement("origin")));
    }
    b.g.validate();
  } catch (const UrdfError&) {
    throw;
  } catch (const ModelError& err) {
    throw UrdfError(source + ": " + err.what());
  }
  return b.g;
}

ClosedLinkModel load_closed_link_urdf(const std::string& path) {
  return load_closed_link_urdf_string(read_urdf_file(path), path);
}

}  // namespace flexdyn
