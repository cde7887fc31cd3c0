// The XML side of URDF loading (urdf_xml.hpp).
#include "urdf_xml.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <regex>
#include <sstream>
#include <urdf_parser/urdf_parser.h>
#include <vector>

#include "flexdyn/exception.hpp"
#include "xml_nesting.hpp"

namespace flexdyn {
namespace detail {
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

/// Leaves each link owned by the model's map alone, so links are freed one at a time.
void unlink(const urdf::ModelInterfaceSharedPtr& model) {
  if (!model) return;
  for (auto& entry : model->links_) {
    entry.second->child_links.clear();
    entry.second->child_joints.clear();
  }
}

/// Offset of the first byte of `s` that does not continue a valid UTF-8 sequence, or -1 (RFC 3629:
/// no overlong forms, surrogates or code points above U+10FFFF).
long first_invalid_utf8(const char* s) {
  const auto* b = reinterpret_cast<const unsigned char*>(s);
  for (long i = 0; b[i];) {
    const unsigned c = b[i];
    int more = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the range of the first continuation byte
    if (c < 0x80) { ++i; continue; }
    if (c >= 0xC2 && c <= 0xDF) more = 1;
    else if (c == 0xE0) more = 2, lo = 0xA0;
    else if (c == 0xED) more = 2, hi = 0x9F;
    else if (c >= 0xE1 && c <= 0xEF) more = 2;
    else if (c == 0xF0) more = 3, lo = 0x90;
    else if (c == 0xF4) more = 3, hi = 0x8F;
    else if (c >= 0xF1 && c <= 0xF3) more = 3;
    else return i;
    for (int k = 1; k <= more; ++k) {
      const unsigned d = b[i + k];
      if (d < (k == 1 ? lo : 0x80) || d > (k == 1 ? hi : 0xBF)) return i;
    }
    i += 1 + more;
  }
  return -1;
}

/// UrdfError at the first element whose tag, attribute name or attribute value is not UTF-8:
/// names and values end up in the model's names, errors and warnings, which are UTF-8 text.
/// Text and comments are not checked (the loader does not use them). Iterative: nesting is bounded.
void check_utf8(const TiXmlElement* root, const std::string& source) {
  auto refuse = [&](const TiXmlElement* e, const std::string& what, const char* text, long at) {
    std::ostringstream os;
    const std::string shown(text, std::min<std::size_t>(std::strlen(text), 60));  // as written (the error
    os << source << ":" << e->Row() << ": " << what << " \"" << shown  // translator escapes the byte)
       << (shown.size() < std::strlen(text) ? "...\"" : "\"") << " is not valid UTF-8 (byte 0x" << std::hex
       << static_cast<unsigned>(static_cast<unsigned char>(text[at])) << std::dec << " at offset " << at << " of it"
       << "); URDF is XML, whose names and values are UTF-8 text (re-save the file as UTF-8)";
    throw UrdfError(os.str());
  };
  const TiXmlNode* node = root;
  while (node) {
    if (const TiXmlElement* e = node->ToElement()) {
      if (const long at = first_invalid_utf8(e->Value()); at >= 0) refuse(e, "an element's tag", e->Value(), at);
      for (const TiXmlAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
        if (const long at = first_invalid_utf8(a->Name()); at >= 0)
          refuse(e, std::string("an attribute name of <") + e->Value() + ">", a->Name(), at);
        if (const long at = first_invalid_utf8(a->Value()); at >= 0)
          refuse(e, std::string("attribute '") + a->Name() + "' of <" + e->Value() + ">", a->Value(), at);
      }
      if (const TiXmlNode* child = e->FirstChildElement()) {
        node = child;
        continue;
      }
    }
    while (node && node != root && !node->NextSiblingElement()) node = node->Parent();
    node = node && node != root ? node->NextSiblingElement() : nullptr;
  }
}

}  // namespace

XmlLines check_xml(const std::string& xml, const std::string& source) {
  const detail::XmlNesting deep = detail::first_too_deep(xml);
  if (deep.depth > 0)
    throw UrdfError(source + ":" + std::to_string(deep.line) + ": XML elements nested deeper than " +
                    std::to_string(detail::kMaxXmlNesting) +
                    " levels (a URDF needs about six); refused before parsing");
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    std::ostringstream os;
    os << source << ":" << doc.ErrorRow() << ":" << doc.ErrorCol() << ": malformed XML: " << doc.ErrorDesc();
    throw UrdfError(os.str());
  }
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw UrdfError(source + ": not a URDF file (no <robot> element)");
  check_utf8(robot, source);
  XmlLines lines;
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link"))
    if (const char* n = e->Attribute("name")) lines.link[n] = e->Row();
  std::map<std::string, std::pair<std::string, int>> parent_joint;  // child link -> its joint and line
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const char* n = e->Attribute("name");
    if (n) lines.joint[n] = e->Row();
    const TiXmlElement* child = e->FirstChildElement("child");
    const char* c = child ? child->Attribute("link") : nullptr;
    if (!n || !c) continue;  // urdfdom names what is missing
    const auto [it, first] = parent_joint.emplace(c, std::make_pair(std::string(n), e->Row()));
    if (!first)  // urdfdom would link the child twice: a cycle its tree walk never leaves
      throw UrdfError(source + ":" + std::to_string(e->Row()) + ": joint '" + n + "': link '" + c +
                      "' is already the child of joint '" + it->second.first + "' (line " +
                      std::to_string(it->second.second) + "); a URDF is a tree, each link has one parent joint");
  }
  return lines;
}

ParsedUrdf::ParsedUrdf(const std::string& xml, const std::string& source, const XmlLines& lines) {
  std::vector<std::string> log;
  {
    std::lock_guard<std::mutex> lock(console_mutex());
    CapturedLog capture;
    console_bridge::useOutputHandler(&capture);
    try {
      model_ = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      capture.lines.push_back(e.what());
    }
    console_bridge::restorePreviousOutputHandler();
    log = capture.lines;
  }
  // urdfdom may log an error (e.g. an unparsable <inertial>) and still return a model
  if (!model_ || !log.empty()) {
    const std::string what = describe_urdfdom_failure(source, lines, log);
    unlink(model_);  // the constructor throws, so the destructor will not run
    throw UrdfError(what);
  }
}

ParsedUrdf::~ParsedUrdf() { unlink(model_); }

}  // namespace detail
}  // namespace flexdyn
