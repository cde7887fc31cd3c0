// Numbers in error messages and event causes: six significant digits, as std::ostream writes them.
#pragma once
#include <sstream>
#include <string>

namespace flexdyn::detail {

inline std::string number(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

}  // namespace flexdyn::detail
