// A contact between a robot and the world or another of its links (SPEC §3-4): a point of a link,
// or a flat patch (a foot sole) of a link, against a plane {x : n . x = offset} of the world, or
// (points only) against a plane fixed in another link's frame `surface` (n and offset in that
// frame's axes: a hand on a moving platform, a foot on a rotating turntable), with Coulomb
// friction mu and a restitution coefficient e. Against a surface link the rows are those of the
// point's velocity relative to the surface's material point it touches, and the force acts on both
// links, equal and opposite.
//
// Rows (the contact's constraint rows and force components, in this order):
//   Point  3 rows (t1, t2, n): the world velocity of the point in the plane's basis [t1 t2 n]
//          (contact_basis; for n = +z, t1 = x and t2 = y, so the rows are world x, y, z); the
//          force is the force on the point, in the same basis. A sliding point has one row, n.
//   Flat   6 rows: the twist of the contact frame in its own axes [v; w] (Pinocchio's LOCAL
//          6-D contact); the force is the wrench on the link at the contact frame, in its axes.
// The contact frame is the model frame `frame` moved by `point` (in that frame's axes). The compliant
// formulation (contact/compliant_contact.hpp) uses points only, with the stiffness parameters below.
#pragma once
#include <string>

#include <Eigen/Core>

namespace flexdyn {

enum class ContactType { Point, Flat };

/// What a contact is doing in the rigid formulation (contact/contact_dynamics.hpp):
///   Open   no rows (the gap may be open or closing)
///   Stick  all rows: the contact point (frame) does not move
///   Slide  the normal row only; the tangential force is -mu lambda_n along the slip direction
enum class ContactMode { Open, Stick, Slide };

const char* to_string(ContactType t);  ///< "point", "flat"
const char* to_string(ContactMode m);  ///< "open", "stick", "slide"

struct Contact {
  std::string name;
  ContactType type = ContactType::Point;
  std::string frame;                                     ///< a frame of the model (link, joint, operational)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       ///< in the frame's axes, m
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();     ///< the plane's normal, world (surface) axes (normalised on add)
  double offset = 0;                                     ///< the plane is n . x = offset, m (x in the surface frame)
  std::string surface;                                   ///< the frame the plane is fixed in; empty: the world
  double friction = 1.0;                                 ///< Coulomb mu >= 0
  double restitution = 0;                                ///< normal restitution e in [0, 1] (0: plastic)
  /// Rigid formulation: a closed bilateral contact holds its point with whatever force it takes
  /// (it neither lifts off nor slips; its forces are still reported) until another contact lands,
  /// which releases it: a walker's stance foot pinned and handed over at heel strike (seed 002's
  /// model, eqs 26-27). The compliant formulation ignores it.
  bool bilateral = false;
  // compliant contact (contact/compliant_contact.hpp): Hunt-Crossley normal force and regularised
  // Coulomb friction
  double stiffness = 1e6;       ///< k in f_n = k d^1.5 (1 + 1.5 alpha d_dot), N/m^1.5
  double dissipation = 0.5;     ///< Hunt-Crossley alpha, s/m
  double stiction_speed = 1e-3; ///< v_s in f_t = -mu f_n v_t / sqrt(|v_t|^2 + v_s^2), m/s

  int rows(ContactMode m) const {
    if (m == ContactMode::Open) return 0;
    if (m == ContactMode::Slide) return 1;
    return type == ContactType::Point ? 3 : 6;
  }
};

/// The orthonormal basis [t1 t2 n] of a plane with unit normal n: t1 is the world axis x (or y
/// when n is within 25 degrees of x) projected on the plane, t2 = n x t1.
Eigen::Matrix3d contact_basis(const Eigen::Vector3d& n);

}  // namespace flexdyn
