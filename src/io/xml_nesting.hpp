// How deeply the elements of an XML document nest, found by one linear scan
// (no parser): the loaders refuse documents nested deeper than
// kMaxXmlNesting before a recursive XML parser (TinyXML, TinyXML-2) sees them.
#pragma once
#include <string>

namespace flexdyn {
namespace detail {

/// URDF needs about six levels (robot/link/visual/geometry/mesh); far deeper nesting is refused.
constexpr int kMaxXmlNesting = 100;

/// Where an element first opens at a depth above `limit` (line and depth), or depth 0 if none.
struct XmlNesting {
  int depth = 0;
  int line = 0;
};

/// Scans start tags, end tags, empty-element tags, comments, CDATA sections, processing
/// instructions and declarations (quoted attribute values may hold '>'); stops at the
/// first element deeper than `limit`. Malformed markup is left to the parser.
XmlNesting first_too_deep(const std::string& xml, int limit = kMaxXmlNesting);

}  // namespace detail
}  // namespace flexdyn
