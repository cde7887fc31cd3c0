#include "xml_nesting.hpp"

#include <cstring>

namespace flexdyn {
namespace detail {
namespace {

/// Index just past `close` at or after `from` (counting newlines on the way), or npos.
std::size_t skip_past(const std::string& s, std::size_t from, const char* close, int& line) {
  const std::size_t end = s.find(close, from);
  const std::size_t stop = end == std::string::npos ? s.size() : end;
  for (std::size_t k = from; k < stop; ++k) line += s[k] == '\n';
  return end == std::string::npos ? end : end + std::strlen(close);
}

/// Index just past the '>' that ends the tag starting at `from`, skipping quoted values.
std::size_t tag_end(const std::string& s, std::size_t from, int& line) {
  char quote = 0;
  for (std::size_t k = from; k < s.size(); ++k) {
    const char c = s[k];
    line += c == '\n';
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '>') {
      return k + 1;
    }
  }
  return std::string::npos;
}

}  // namespace

XmlNesting first_too_deep(const std::string& xml, int limit) {
  int depth = 0, line = 1;
  std::size_t k = 0;
  while (k < xml.size()) {
    const char c = xml[k];
    if (c != '<') {
      line += c == '\n';
      ++k;
      continue;
    }
    if (xml.compare(k, 4, "<!--") == 0) {
      k = skip_past(xml, k + 4, "-->", line);
    } else if (xml.compare(k, 9, "<![CDATA[") == 0) {
      k = skip_past(xml, k + 9, "]]>", line);
    } else if (xml.compare(k, 2, "<?") == 0) {
      k = skip_past(xml, k + 2, "?>", line);
    } else if (xml.compare(k, 2, "<!") == 0 || xml.compare(k, 2, "</") == 0) {
      if (xml[k + 1] == '/') --depth;
      k = tag_end(xml, k + 2, line);
    } else {
      const int start_line = line;
      const std::size_t end = tag_end(xml, k + 1, line);
      if (end == std::string::npos) break;
      if (xml[end - 2] != '/' && ++depth > limit) return XmlNesting{depth, start_line};
      k = end;
    }
    if (k == std::string::npos) break;
  }
  return XmlNesting{};
}

}  // namespace detail
}  // namespace flexdyn
