// A robot whose links and joints form a graph, not a tree (SPEC §1.5, seed ch. 9):
// parallel and closed-link manipulators.
//
// Links are numbered 1..L; link 0 is the base, fixed in the world. Every link frame
// has its origin at the link's centre of mass (add_link shifts a frame given
// elsewhere). Joint j joins link ir (the side nearer the base) and link it (nearer
// the end-effector); its frame is placed on each side: F_ir in link ir's frame and
// F_it in link it's frame. Both frames coincide when the joint is undeformed and
// its angle is zero; the joint rotates about `axis` (joint frame, default z).
// For link i, +i is the set of joints where i is the ir side and -i the set where
// it is the it side (Table 9.3).
//
// Drives (CompliantJointParams::drive): Gear joints are active, with a rotor whose
// angle is a state (seed 9.25); Direct joints take the motor torque about the axis;
// Passive joints rotate freely about the axis. The same graph builds
//   - the compliant closed-link model of seed ch. 9 (closed_chain/closed_link_dynamics.hpp):
//     every link a free body, every joint a 6-DOF spring-dashpot;
//   - the rigid-loop model (closed_chain/rigid_loop_model.hpp): a spanning tree of revolute
//     joints plus loop-closure constraints for the joints left out of the tree.
#pragma once
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <string>
#include <unordered_set>
#include <vector>

#include "flexdyn/compliance/joint_compliance.hpp"
#include "flexdyn/exception.hpp"
#include "flexdyn/model/magnitudes.hpp"
#include "flexdyn/spatial/direction.hpp"
#include "flexdyn/spatial/se3.hpp"
#include "flexdyn/spatial/sparse_constant.hpp"

namespace flexdyn {

struct ClosedLinkBody {
  std::string name;
  double mass = 0;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the centre of mass, link frame
  Eigen::Matrix3d inertia_inverse = Eigen::Matrix3d::Zero();
};

struct ClosedLinkJoint {
  std::string name;
  int ir = 0, it = 0;      ///< link nearer the base, link nearer the end-effector
  SE3Tpl<double> frame_ir;  ///< joint frame in link ir's (centre-of-mass) frame
  SE3Tpl<double> frame_it;  ///< joint frame in link it's (centre-of-mass) frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< rotation axis in the joint frame (unit)
  CompliantJointParams params;                      ///< springs, dampers, backlash, drive, rotor
  bool active() const { return params.drive == DriveType::Gear; }
  /// The placements as sparse constants (structural zeros and ones cost no operation).
  ConstMat3 R_ir, R_it;
  ConstVec3 p_ir, p_it;
  void update_constants() {
    R_ir = ConstMat3(frame_ir.R, 1e-12);
    R_it = ConstMat3(frame_it.R, 1e-12);
    p_ir = ConstVec3(frame_ir.p, 1e-12);
    p_it = ConstVec3(frame_it.p, 1e-12);
  }
};

/// A named point and orientation on a link (an end-effector, a tool frame).
struct ClosedLinkFrame {
  std::string name;
  int link = 0;
  SE3Tpl<double> placement;  ///< in the link's centre-of-mass frame
};

class ClosedLinkModel {
 public:
  std::string name;
  Eigen::Vector3d gravity{0, 0, -9.81};      ///< world frame (m/s^2)
  std::vector<ClosedLinkBody> links{{"base", 0.0, Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()}};
  std::vector<ClosedLinkJoint> joints;
  std::vector<ClosedLinkFrame> frames;
  std::vector<std::vector<int>> plus{{}}, minus{{}};  ///< +i and -i per link (joint indices)
  std::vector<int> rotor;  ///< per joint: index of its rotor state (gear drive) or -1
  std::vector<int> input;  ///< per joint: index of its motor input (gear and direct drive) or -1
  int nrotors = 0, ninputs = 0;

  int nlinks() const { return static_cast<int>(links.size()) - 1; }  ///< L (without the base)
  int njoints() const { return static_cast<int>(joints.size()); }
  /// Sizes of the state as vectors (closed_chain/closed_link_data.hpp) and of the motor inputs.
  int nq() const { return 7 * nlinks() + nrotors; }
  int nv() const { return 6 * nlinks() + nrotors; }
  int nu() const { return ninputs; }

  /// Adds link `name` of mass m with its centre of mass at `com` and inertia I_c about it, both
  /// in the frame the joints will be placed in (`frame`); returns its index. Joint placements
  /// given later in that frame are shifted to the centre-of-mass frame.
  int add_link(const std::string& link_name, double mass, const Eigen::Vector3d& com, const Eigen::Matrix3d& I_c) {
    if (link_names_.count(link_name))
      throw ModelError("closed-link model: duplicate link name '" + link_name + "'");
    if (!(mass >= kMinPositiveInertia) || !std::isfinite(mass)) {
      std::ostringstream os;
      os << "link '" << link_name << "': mass must be positive (at least " << kMinPositiveInertia
         << " kg) and finite, got " << mass;
      throw ModelError(os.str());
    }
    if (!com.allFinite()) throw ModelError("link '" + link_name + "': centre of mass has non-finite entries");
    detail::check_at_most(mass, kMaxMass, "link '" + link_name + "'", "mass", "kg");
    for (int k = 0; k < 3; ++k) {
      detail::check_at_most(com[k], kMaxLength, "link '" + link_name + "'", "centre-of-mass coordinate", "m");
      for (int l = 0; l < 3; ++l)
        detail::check_at_most(I_c(k, l), kMaxInertia, "link '" + link_name + "'", "rotational inertia entry",
                              "kg m^2");
    }
    check_spd_inertia(I_c, link_name);
    links.push_back({link_name, mass, I_c, I_c.inverse()});
    link_names_.insert(link_name);
    com_.push_back(com);
    plus.emplace_back();
    minus.emplace_back();
    return nlinks();
  }

  /// Adds joint `name` between links ir and it; the placements are in the frames the links were
  /// given in (add_link), not yet shifted to the centre of mass.
  int add_joint(const std::string& joint_name, int ir, int it, const SE3Tpl<double>& placement_ir,
                const SE3Tpl<double>& placement_it, const CompliantJointParams& params,
                const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ()) {
    const int L = nlinks();
    if (joint_names_.count(joint_name))
      throw ModelError("closed-link model: duplicate joint name '" + joint_name + "'");
    if (ir < 0 || ir > L || it < 0 || it > L)
      throw ModelError("joint '" + joint_name + "': link index out of range (ir = " + std::to_string(ir) +
                       ", it = " + std::to_string(it) + ", the model has links 0.." + std::to_string(L) + ")");
    if (ir == it) throw ModelError("joint '" + joint_name + "': joins link " + std::to_string(ir) + " to itself");
    for (int k = 0; k < 3; ++k) {
      detail::check_at_most(placement_ir.p[k], kMaxLength, "joint '" + joint_name + "'", "placement coordinate", "m");
      detail::check_at_most(placement_it.p[k], kMaxLength, "joint '" + joint_name + "'", "placement coordinate", "m");
    }
    if (it == 0) throw ModelError("joint '" + joint_name + "': the base (link 0) can only be the ir side");
    Eigen::Vector3d unit;
    if (!unit_direction(axis, unit))
      throw ModelError("joint '" + joint_name + "': the axis must be a non-zero finite vector");
    params.validate(joint_name);
    if (params.has_friction())
      throw ModelError("joint '" + joint_name + "': rotor and joint friction are not modelled in closed chains "
                       "(CompliantModel, SmallDeformationModel and DrivetrainModel carry them)");
    if (params.backlash > 0 && params.drive != DriveType::Gear)
      throw ModelError("joint '" + joint_name + "': backlash needs a gear-driven joint");
    ClosedLinkJoint j;
    j.name = joint_name;
    j.ir = ir;
    j.it = it;
    j.frame_ir = shift(ir, placement_ir);
    j.frame_it = shift(it, placement_it);
    j.axis = unit;
    j.params = params;
    j.update_constants();
    if (params.drive != DriveType::Gear) params.check_isotropic_tilt(j.axis, joint_name);
    const int index = njoints();
    joints.push_back(j);
    joint_names_.insert(joint_name);
    plus[ir].push_back(index);
    minus[it].push_back(index);
    rotor.push_back(params.drive == DriveType::Gear ? nrotors++ : -1);
    input.push_back(params.drive != DriveType::Passive ? ninputs++ : -1);
    return index;
  }

  /// Adds a frame on `link`, placed in the frame the link was given in.
  int add_frame(const std::string& frame_name, int link, const SE3Tpl<double>& placement) {
    if (link < 0 || link > nlinks())
      throw ModelError("frame '" + frame_name + "': link index " + std::to_string(link) + " out of range");
    frames.push_back({frame_name, link, shift(link, placement)});
    return static_cast<int>(frames.size()) - 1;
  }

  int link_index(const std::string& n) const {
    for (int i = 0; i < static_cast<int>(links.size()); ++i)
      if (links[i].name == n) return i;
    return -1;
  }
  int joint_index(const std::string& n) const {
    for (int j = 0; j < njoints(); ++j)
      if (joints[j].name == n) return j;
    return -1;
  }
  int frame_index(const std::string& n) const {
    for (int f = 0; f < static_cast<int>(frames.size()); ++f)
      if (frames[f].name == n) return f;
    return -1;
  }
  /// Centre of mass of link i in the frame it was given in.
  const Eigen::Vector3d& com(int i) const { return com_[static_cast<std::size_t>(i)]; }

  /// Checks that every link is reached from the base through the joints and carries at least one
  /// joint; throws ModelError naming the first link that is not.
  void validate() const {
    const int L = nlinks();
    std::vector<bool> reached(static_cast<std::size_t>(L + 1), false);
    std::vector<int> todo{0};  // links reached from the base, through joints either way: O(links + joints)
    reached[0] = true;
    while (!todo.empty()) {
      const int l = todo.back();
      todo.pop_back();
      for (const auto* side : {&plus[l], &minus[l]})
        for (const int k : *side)
          for (const int other : {joints[k].ir, joints[k].it})
            if (!reached[other]) {
              reached[other] = true;
              todo.push_back(other);
            }
    }
    for (int i = 1; i <= L; ++i)
      if (!reached[i])
        throw ModelError("link '" + links[i].name + "' is not connected to the base through any chain of joints");
  }

 private:
  std::vector<Eigen::Vector3d> com_{Eigen::Vector3d::Zero()};
  std::unordered_set<std::string> link_names_{"base"}, joint_names_;  ///< for the duplicate checks

  SE3Tpl<double> shift(int link, const SE3Tpl<double>& placement) const {
    SE3Tpl<double> s = placement;
    s.p -= com_[static_cast<std::size_t>(link)];
    return s;
  }

  static void check_spd_inertia(const Eigen::Matrix3d& I, const std::string& link) {
    if (!I.allFinite()) throw ModelError("link '" + link + "': inertia has non-finite entries");
    if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1 + I.cwiseAbs().maxCoeff()))
      throw ModelError("link '" + link + "': inertia is not symmetric");
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    if (!(ev[0] >= kMinPositiveInertia) || !I.inverse().allFinite()) {
      std::ostringstream os;
      os << "link '" << link << "': inertia must be positive definite and invertible (smallest eigenvalue " << ev[0]
         << ", at least " << kMinPositiveInertia << " kg m^2 needed)";
      throw ModelError(os.str());
    }
    if (ev[2] > ev[0] + ev[1] + 1e-9 * ev[2])
      throw ModelError("link '" + link + "': inertia violates the triangle inequality (eigenvalues " +
                       std::to_string(ev[0]) + ", " + std::to_string(ev[1]) + ", " + std::to_string(ev[2]) + ")");
  }
};

}  // namespace flexdyn
