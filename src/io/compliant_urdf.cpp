// The <flexdyn:compliance> URDF extension (see io/compliant_urdf.hpp), read
// with TinyXML (the XML layer urdfdom itself uses).
#include "flexdyn/io/compliant_urdf.hpp"

#include <tinyxml.h>

#include "compliance_reader.hpp"
#include "flexdyn/io/urdf.hpp"

namespace flexdyn {

CompliantModel load_compliant_urdf_string(const std::string& xml, bool floating_base, const std::string& source) {
  const Model rigid = load_urdf_string(xml, floating_base, source);  // also validates the XML
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  std::vector<bool> is(static_cast<std::size_t>(rigid.njoints), false);
  std::vector<CompliantJointParams> params(static_cast<std::size_t>(rigid.njoints));
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* comp = j->FirstChildElement("flexdyn:compliance");
    if (!comp) continue;
    const std::string name = j->Attribute("name") ? j->Attribute("name") : "";
    if (!rigid.existJointName(name))
      throw UrdfError(source + ":" + std::to_string(comp->Row()) + ": joint '" + name +
                      "': <flexdyn:compliance> on a fixed joint (only moving joints can be compliant)");
    const int id = rigid.joint_id(name);
    params[id] = detail::ComplianceReader(source, name, j->Row()).read(comp);
    is[id] = true;
  }
  try {
    return CompliantModel(rigid, is, params);
  } catch (const UrdfError&) {
    throw;
  } catch (const ModelError& e) {
    throw UrdfError(source + ": " + e.what());
  }
}

CompliantModel load_compliant_urdf(const std::string& path, bool floating_base) {
  return load_compliant_urdf_string(read_urdf_file(path), floating_base, path);
}

}  // namespace flexdyn
