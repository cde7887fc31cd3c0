// Contact descriptions (contact/contact.hpp).
#include "flexdyn/contact/contact.hpp"

#include <cmath>

namespace flexdyn {

const char* to_string(ContactType t) { return t == ContactType::Point ? "point" : "flat"; }

const char* to_string(ContactMode m) {
  switch (m) {
    case ContactMode::Open: return "open";
    case ContactMode::Stick: return "stick";
    case ContactMode::Slide: return "slide";
  }
  return "?";
}

Eigen::Matrix3d contact_basis(const Eigen::Vector3d& n) {
  const Eigen::Vector3d e = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix3d B;
  B.col(0) = (e - e.dot(n) * n).normalized();
  B.col(1) = n.cross(B.col(0));
  B.col(2) = n;
  return B;
}

}  // namespace flexdyn
