// Model: what the robot is (topology, joints, inertias, frames, gravity).
// Immutable during algorithm calls, so one Model serves many threads, each
// with its own Data. Joint 0 is the fixed "universe"; joints are stored in an
// order where every parent precedes its children (depth-first for URDF).
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "flexdyn/exception.hpp"
#include "flexdyn/model/frame.hpp"
#include "flexdyn/model/joint.hpp"
#include "flexdyn/model/magnitudes.hpp"
#include "flexdyn/spatial/direction.hpp"
#include "flexdyn/spatial/inertia.hpp"

namespace flexdyn {

template <typename S>
struct ModelTpl {
  using Scalar = S;
  /// Vector argument type of the algorithms (any contiguous vector of Scalar).
  using ConstVectorRef = Eigen::Ref<const VectorX<S>>;

  int nq = 0;           ///< size of the configuration vector q
  int nv = 0;           ///< size of the velocity vector v
  int njoints = 1;      ///< number of joints including the universe (joint 0)
  std::string name;

  std::vector<int> parents{0};                      ///< parent joint of each joint
  std::vector<std::string> names{"universe"};       ///< joint names
  AlignedVector<JointModelTpl<S>> joints{JointModelTpl<S>()};
  AlignedVector<SE3Tpl<S>> placements{SE3Tpl<S>()};  ///< joint frame in parent joint frame at q = 0
  AlignedVector<InertiaTpl<S>> inertias{InertiaTpl<S>()};  ///< body carried by each joint, joint frame
  std::vector<std::vector<int>> children{{}};
  AlignedVector<FrameTpl<S>> frames;

  /// Gravity as a spatial acceleration [linear; angular] in the world frame.
  Vector6<S> gravity = (Vector6<S>() << S(0), S(0), S(-9.81), S(0), S(0), S(0)).finished();

  // Per-coordinate properties (URDF <limit> and <dynamics>), sizes nq or nv.
  VectorX<S> lower_position_limit, upper_position_limit;  // nq
  VectorX<S> velocity_limit, effort_limit, damping, friction;  // nv
  /// Per coordinate of v (default 0): the reflected inertia of a geared rotor, N^2 I_a (kg m^2 for
  /// a revolute dof, kg for a prismatic one), Pinocchio's `model.armature`. The algorithms add it
  /// to the diagonal of M: crba M += diag(armature), rnea tau += armature .* a, aba
  /// D = S^T I^A S + armature. A rotor that only spins about its own axis (no gyroscopic coupling
  /// to the link carrying it) is exactly this term. Non-negative and finite (algorithm/check.hpp).
  VectorX<S> armature;  // nv

  /// What the loader accepted but the user should read (e.g. physically inconsistent inertias
  /// in a URDF), one message per item, naming the file, line, link and values.
  std::vector<std::string> warnings;

  ModelTpl() {
    FrameTpl<S> f;
    f.name = "universe";
    f.type = FrameType::FixedJoint;
    frames.push_back(f);
  }

  /// Adds a joint under `parent` with the given placement; returns its index.
  int add_joint(int parent, const JointModelTpl<S>& joint_in, const SE3Tpl<S>& placement,
                const std::string& joint_name) {
    if (parent < 0 || parent >= njoints)
      throw ModelError("add_joint('" + joint_name + "'): parent index " + std::to_string(parent) +
                       " does not exist (model has " + std::to_string(njoints) + " joints)");
    if (existJointName(joint_name))
      throw ModelError("add_joint: a joint named '" + joint_name + "' already exists");
    // Depth-first order keeps every subtree's velocity coordinates contiguous (CRBA relies on it).
    if (!is_ancestor_of_last(parent))
      throw ModelError("add_joint('" + joint_name + "'): joints must be added in depth-first order: parent '" +
                       names[parent] + "' is not the last added joint '" + names[njoints - 1] +
                       "' or one of its ancestors");
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l)
        if (!std::isfinite(value_of(placement.R(k, l))) || !std::isfinite(value_of(placement.p[k])))
          throw ModelError("add_joint('" + joint_name + "'): placement has non-finite entries");
    for (int k = 0; k < 3; ++k)
      detail::check_at_most(value_of(placement.p[k]), kMaxLength, "add_joint('" + joint_name + "')",
                            "placement coordinate", "m");
    JointModelTpl<S> j = joint_in;
    if (j.type != JointType::FreeFlyer) {
      Vector3<S> unit;
      if (!unit_direction(j.axis, unit))
        throw ModelError("add_joint('" + joint_name + "'): joint axis must be a non-zero finite vector");
      j = JointModelTpl<S>::make(j.type, unit);
    }
    j.idx_q = nq;
    j.idx_v = nv;
    const int id = njoints++;
    parents.push_back(parent);
    names.push_back(joint_name);
    joints.push_back(j);
    placements.push_back(placement);
    inertias.push_back(InertiaTpl<S>());
    children.push_back({});
    children[parent].push_back(id);
    close_subtrees_below(parent);
    closed_nv_subtree_.push_back(kOpen);
    joint_index_[joint_name] = id;
    nq += j.nq();
    nv += j.nv();
    append_limits(j);
    FrameTpl<S> f;
    f.name = joint_name;
    f.parent_joint = id;
    f.parent_frame = 0;
    f.type = FrameType::Joint;
    frames.push_back(f);
    return id;
  }

  /// Rigidly attaches a body (given in a frame placed at `placement` in the joint frame).
  void append_body(int joint, const InertiaTpl<S>& body, const SE3Tpl<S>& placement = SE3Tpl<S>()) {
    check_joint_index(joint, "append_body");
    bool finite = std::isfinite(value_of(body.mass));
    for (int k = 0; k < 3; ++k) {
      finite = finite && std::isfinite(value_of(body.com[k])) && std::isfinite(value_of(placement.p[k]));
      for (int l = 0; l < 3; ++l)
        finite = finite && std::isfinite(value_of(body.I_c(k, l))) && std::isfinite(value_of(placement.R(k, l)));
    }
    if (!finite) throw ModelError("append_body: non-finite mass, centre of mass, inertia or placement on joint '" +
                                  names[joint] + "'");
    if (value_of(body.mass) < 0)
      throw ModelError("append_body: negative mass " + std::to_string(value_of(body.mass)) +
                       " on joint '" + names[joint] + "'");
    const std::string where = "append_body: the body on joint '" + names[joint] + "'";
    detail::check_at_most(value_of(body.mass), kMaxMass, where, "has mass", "kg");
    for (int k = 0; k < 3; ++k) {
      detail::check_at_most(value_of(body.com[k]), kMaxLength, where, "has a centre-of-mass coordinate", "m");
      detail::check_at_most(value_of(placement.p[k]), kMaxLength, where, "is placed at a coordinate", "m");
      for (int l = 0; l < 3; ++l)
        detail::check_at_most(value_of(body.I_c(k, l)), kMaxInertia, where, "has a rotational inertia entry",
                              "kg m^2");
    }
    if (value_of(body.mass) > 0 && value_of(body.mass) < kMinPositiveInertia) {
      // (a tiny rotational inertia is harmless next to a mass, and real robots have them: iCub's
      // 2.4e-35 kg m^2; aba refuses an articulated inertia whose reciprocal would overflow)
      std::ostringstream os;
      os << where << " has mass " << value_of(body.mass) << " kg, positive but below " << kMinPositiveInertia
         << " kg: no physical body is that light, and the algorithms' reciprocals of it overflow (use 0 for none)";
      throw ModelError(os.str());
    }
    inertias[joint] += body.transformed(placement);
  }

  /// Adds a frame; returns its index.
  int add_frame(const FrameTpl<S>& f) {
    check_joint_index(f.parent_joint, "add_frame('" + f.name + "')");
    for (int k = 0; k < 3; ++k)
      detail::check_at_most(value_of(f.placement.p[k]), kMaxLength, "add_frame('" + f.name + "')",
                            "placement coordinate", "m");
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l)
        if (!std::isfinite(value_of(f.placement.R(k, l))) || !std::isfinite(value_of(f.placement.p[k])))
          throw ModelError("add_frame('" + f.name + "'): placement has non-finite entries");
    frames.push_back(f);
    return static_cast<int>(frames.size()) - 1;
  }

  int nframes() const { return static_cast<int>(frames.size()); }

  bool existJointName(const std::string& n) const { return joint_index_.count(n) > 0; }
  int joint_id(const std::string& n) const {
    const auto it = joint_index_.find(n);
    if (it == joint_index_.end()) throw ArgumentError("no joint named '" + n + "'");
    return it->second;
  }

  /// Number of velocity coordinates of joint i and all its descendants: in depth-first order they
  /// are the contiguous columns [idx_v, idx_v + nv_subtree(i)) (nv for the universe).
  int nv_subtree(int i) const {
    const int closed = closed_nv_subtree_[static_cast<std::size_t>(i)];
    return closed != kOpen ? closed : nv - (i == 0 ? 0 : joints[i].idx_v);
  }

  /// The joints from the universe (0) to joint i, in that order.
  std::vector<int> support(int i) const {
    std::vector<int> path;
    for (int a = i; a > 0; a = parents[a]) path.push_back(a);
    path.push_back(0);
    std::reverse(path.begin(), path.end());
    return path;
  }
  int frame_id(const std::string& n) const {
    for (int i = 0; i < nframes(); ++i)
      if (frames[i].name == n) return i;
    throw ArgumentError("no frame named '" + n + "'");
  }
  /// Frame id by name, preferring a body frame when a joint and a link share a name.
  int frame_id(const std::string& n, FrameType t) const {
    for (int i = 0; i < nframes(); ++i)
      if (frames[i].name == n && frames[i].type == t) return i;
    return frame_id(n);
  }

  void check_joint_index(int joint, const std::string& where) const {
    if (joint < 0 || joint >= njoints)
      throw ModelError(where + ": joint index " + std::to_string(joint) + " out of range [0, " +
                       std::to_string(njoints) + ")");
  }

  template <typename T>
  ModelTpl<T> cast() const {
    ModelTpl<T> m;
    m.nq = nq; m.nv = nv; m.njoints = njoints; m.name = name;
    m.parents = parents; m.names = names; m.children = children;
    m.closed_nv_subtree_ = closed_nv_subtree_; m.joint_index_ = joint_index_;
    m.joints.clear(); m.placements.clear(); m.inertias.clear(); m.frames.clear();
    for (const auto& j : joints) m.joints.push_back(j.template cast<T>());
    for (const auto& p : placements) m.placements.push_back(p.template cast<T>());
    for (const auto& I : inertias) m.inertias.push_back(I.template cast<T>());
    for (const auto& f : frames) m.frames.push_back(f.template cast<T>());
    m.gravity = gravity.template cast<T>();
    m.lower_position_limit = lower_position_limit.template cast<T>();
    m.upper_position_limit = upper_position_limit.template cast<T>();
    m.velocity_limit = velocity_limit.template cast<T>();
    m.effort_limit = effort_limit.template cast<T>();
    m.damping = damping.template cast<T>();
    m.friction = friction.template cast<T>();
    m.armature = armature.template cast<T>();
    m.warnings = warnings;
    return m;
  }

 private:
  template <typename T>
  friend struct ModelTpl;

  static constexpr int kOpen = -1;
  /// nv_subtree of each joint whose subtree is complete (no joint can be added below it in
  /// depth-first order); kOpen for the universe, the last joint and its ancestors, whose
  /// subtrees still end at the last coordinate. Kept so adding a joint costs O(1) amortised.
  std::vector<int> closed_nv_subtree_{kOpen};
  std::unordered_map<std::string, int> joint_index_{{"universe", 0}};  ///< joint by name

  /// Whether `a` is the last added joint or one of its ancestors (walks up from the last joint).
  bool is_ancestor_of_last(int a) const {
    int k = njoints - 1;
    while (k != a && k > 0) k = parents[k];
    return k == a;
  }
  /// A joint added below `parent` completes the subtrees of the joints from the last one up to
  /// (not including) `parent`: each is walked once over the model's construction.
  void close_subtrees_below(int parent) {
    for (int k = njoints - 2; k != parent && k > 0; k = parents[k])  // njoints already counts the new joint
      closed_nv_subtree_[k] = nv - joints[k].idx_v;
  }

  void append_limits(const JointModelTpl<S>& j) {
    const double inf = std::numeric_limits<double>::infinity();
    auto grow = [](VectorX<S>& v, int n, double value) {
      const Eigen::Index old = v.size();
      v.conservativeResize(old + n);
      for (Eigen::Index k = old; k < v.size(); ++k) v[k] = S(value);
    };
    const bool ff = j.type == JointType::FreeFlyer;
    grow(lower_position_limit, j.nq(), -inf);
    grow(upper_position_limit, j.nq(), inf);
    if (ff) {  // quaternion components are bounded by 1
      for (int k = 3; k < 7; ++k) {
        lower_position_limit[nq - 7 + k] = S(-1);
        upper_position_limit[nq - 7 + k] = S(1);
      }
    }
    grow(velocity_limit, j.nv(), inf);
    grow(effort_limit, j.nv(), inf);
    grow(damping, j.nv(), 0.0);
    grow(friction, j.nv(), 0.0);
    grow(armature, j.nv(), 0.0);
  }
};

using Model = ModelTpl<double>;

}  // namespace flexdyn
