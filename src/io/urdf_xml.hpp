// Internal: the XML side of URDF loading. TinyXML checks the document (nesting depth first,
// then well-formedness, one parent joint per link) and gives the line numbers of links and
// joints; urdfdom parses the robot, its console_bridge messages captured into a UrdfError that
// names the element and line. Not installed.
#pragma once
#include <map>
#include <string>

#include <urdf_world/types.h>
#include <urdf_model/model.h>

namespace flexdyn {
namespace detail {

/// Line numbers of the <link> and <joint> elements, by name.
struct XmlLines {
  std::map<std::string, int> link, joint;
};

/// UrdfError (with file and line) unless `xml` is a well-formed <robot> document, nested at most
/// kMaxXmlNesting deep, whose links each have at most one parent joint.
XmlLines check_xml(const std::string& xml, const std::string& source);

/// urdfdom's model of a checked document (UrdfError naming urdfdom's complaint otherwise).
/// Freeing it unlinks the tree first: urdfdom's links own their children (shared pointers), so
/// freeing a long chain from its root would recurse once per link and overflow the stack.
class ParsedUrdf {
 public:
  ParsedUrdf(const std::string& xml, const std::string& source, const XmlLines& lines);
  ~ParsedUrdf();
  ParsedUrdf(const ParsedUrdf&) = delete;
  ParsedUrdf& operator=(const ParsedUrdf&) = delete;
  const urdf::ModelInterface& model() const { return *model_; }

 private:
  urdf::ModelInterfaceSharedPtr model_;
};

}  // namespace detail
}  // namespace flexdyn
