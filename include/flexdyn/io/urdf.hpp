// Loading robots from URDF (urdfdom). Joint order, frames and the
// configuration layout follow Pinocchio's URDF parser, so results compare
// one-to-one:
//  - joints in depth-first order of the link tree (children in urdfdom's order);
//  - "fixed" joints are not joints: the child link is merged into its parent
//    body and a fixed_joint frame and a body frame are added;
//  - "continuous" joints are revolute_unbounded (q = [cos, sin]);
//  - floating_base = true adds a free-flyer joint "root_joint" under the root link.
//
// Inertias. Every URDF that urdfdom parses is accepted when the algorithms can
// handle it. A link's inertia that is physically inconsistent (rotational
// inertia not positive semi-definite, principal moments violating the triangle
// inequality I1 + I2 >= I3, or a rotational inertia without mass) is reported in
// Model::warnings, and kept as written unless UrdfOptions::repair says otherwise;
// UrdfOptions::strict refuses it instead. Links without <inertial> and massless
// links are fine wherever the bodies below them keep the articulated inertia
// positive definite.
//
// Mass matrices that are not positive definite. The loader runs the backward pass
// of ABA (the articulated-body inertias I^A, RBDA section 7.3) at two random
// configurations. A joint about which D = S^T I^A S is at most 1e-10 of the same
// projection of the composite inertia of its subtree at both (for a free flyer:
// I^A scaled to a unit diagonal has an eigenvalue at most 1e-10) is one about
// which the mass matrix is singular: the links it moves carry no mass or inertia
// that its own motion could act on (a massless leaf link such as Romeo's fingers,
// a link without <inertial>, a point mass on its own axis, a massless link between
// two coaxial joints). When D is negative the mass matrix is indefinite there
// (bodies with inconsistent inertias). Each such joint is a warning in
// Model::warnings, naming file, line, link and joint: "the mass matrix is singular
// about joint X; forward dynamics (aba) is undefined there". The model loads:
// rnea, crba, kinematics, frames and Jacobians work (and agree with Pinocchio);
// aba raises ModelError naming the joint (see aba.hpp). strict refuses the model
// (UrdfError naming the first such joint's link and line, and how many there are).
// InertiaRepair::Clamp makes them usable, see there.
// A body moved by a joint (a link and the links fixed to it) whose rotational
// inertia is not positive semi-definite (a link's warning already says so) is
// also listed in the warnings, saying whether the mass matrix stays positive
// definite about its joint; with a positive definite mass matrix the algorithms
// handle it, as Pinocchio does (romeo_laas_small's hips and base).
//
// Every failure raises UrdfError naming the file and, where there is one, the
// link or joint and its line in the file. Failures that no option turns into a
// warning, because the model could not be built: a non-finite number or a
// negative mass in an <inertial>, a zero joint axis, a planar joint, limits with
// lower > upper, and whatever urdfdom refuses.
// Round-off: a principal moment or triangle defect counts only beyond
// 1e-9 of the largest principal moment plus mass * (1 um)^2.
#pragma once
#include <string>

#include "flexdyn/model/model.hpp"

namespace flexdyn {

/// What the loader does with a link whose inertia is physically inconsistent.
enum class InertiaRepair {
  /// Keep the inertia as written (it is listed in Model::warnings).
  None,
  /// Clamp the link's second moments of mass. With principal moments l1, l2, l3 (axes R),
  /// the second moments along the principal axes are s_k = (l1 + l2 + l3)/2 - l_k (they
  /// are m * variance of the mass distribution, and a physical body has s_k >= 0, which is
  /// the triangle inequality). Each s_k is raised to at least s_min = 1e-3 * max_k s_k
  /// (a plate about 3 % as thick as it is wide), and the inertia becomes
  /// R diag(l'_k) R^T with l'_k = s'_1 + s'_2 + s'_3 - s'_k. Hence: the largest principal
  /// moment is kept, the two smaller ones are raised by the same amount, the result is
  /// positive definite and satisfies I1 + I2 > I3 (when no s_k is positive, e.g. a negative
  /// definite inertia, the link becomes a point mass). Mass, centre of mass and axes are kept;
  /// consistent links (including point masses and massless links) are left as written.
  /// A link with zero mass but a rotational inertia is reported, not changed.
  ///
  /// Clamp also regularizes every joint about which the mass matrix is singular (see above):
  /// the body of each such joint gets a solid sphere of mass 1e-3 kg (1 g) and radius 1e-2 m
  /// centred at the origin of the joint frame, i.e. mass 1e-3 kg at the joint and a rotational
  /// inertia of (2/5) m r^2 = 4e-8 kg m^2 about every axis through it. Then the articulated
  /// inertia about the joint is positive definite and aba is defined. This changes the dynamics
  /// slightly: 1 g (9.8e-3 N of weight) more at each such joint, and the regularized joints get
  /// large but finite accelerations (1 N m on a finger with nothing else to move: 2.5e7 rad/s^2).
  /// Each regularized joint is listed in the warnings ("repaired (clamp)"); one that is still
  /// singular with its sphere (a massless link between two coaxial joints under a body of more
  /// than about 400 kg m^2 about the axis) is listed as such.
  Clamp,
};

/// Options of the URDF loader; the defaults accept every model the algorithms can handle.
struct UrdfOptions {
  /// Refuse physically inconsistent inertias and mass matrices that are not positive definite
  /// (UrdfError) instead of listing them in Model::warnings. The file is checked as written,
  /// whatever `repair` says.
  bool strict = false;
  /// Repair of physically inconsistent inertias (each repair is still listed in the warnings).
  InertiaRepair repair = InertiaRepair::None;
};

/// The repair named `name` ("none" or "clamp"); ArgumentError naming the choices otherwise.
InertiaRepair inertia_repair_from_name(const std::string& name);

/// Loads the URDF file at `path`.
Model load_urdf(const std::string& path, bool floating_base = false, const UrdfOptions& options = UrdfOptions());

/// The text of a URDF file; UrdfError naming the path when it cannot be read.
std::string read_urdf_file(const std::string& path);

/// Loads a URDF from its XML text; `source_name` is used in error messages and warnings.
Model load_urdf_string(const std::string& xml, bool floating_base = false,
                       const std::string& source_name = "<string>", const UrdfOptions& options = UrdfOptions());

}  // namespace flexdyn
