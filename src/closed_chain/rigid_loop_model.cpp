// The spanning tree and loop closures of a closed-link graph (closed_chain/rigid_loop_model.hpp).
#include "flexdyn/closed_chain/rigid_loop_model.hpp"

#include <algorithm>

namespace flexdyn {

namespace {

/// Two unit vectors completing a to a right-handed orthonormal basis (u1, u2, a).
void complete_basis(const Eigen::Vector3d& a, Eigen::Vector3d& u1, Eigen::Vector3d& u2) {
  const Eigen::Vector3d t = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u1 = (t - a * a.dot(t)).normalized();
  u2 = a.cross(u1);
}

}  // namespace

RigidLoopModel::RigidLoopModel(const ClosedLinkModel& g) : graph(g) {
  graph.validate();
  const int L = g.nlinks(), NJ = g.njoints();
  tree.name = g.name;
  tree.gravity.setZero();
  tree.gravity.template head<3>() = g.gravity;
  tree_joint.assign(static_cast<std::size_t>(NJ), -1);
  link_joint.assign(static_cast<std::size_t>(L + 1), -1);
  link_joint[0] = 0;
  // link frame (centre of mass) relative to the tree-joint frame carrying it
  std::vector<SE3> com_in_joint(static_cast<std::size_t>(L + 1));
  // spanning tree with the actuated joints first (greedy on the graph's cycle matroid: it holds
  // every actuated joint unless they form a loop by themselves), then oriented from the base
  std::vector<int> order(static_cast<std::size_t>(NJ)), root(static_cast<std::size_t>(L + 1));
  for (int j = 0; j < NJ; ++j) order[j] = j;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return g.joints[a].params.drive != DriveType::Passive && g.joints[b].params.drive == DriveType::Passive;
  });
  for (int i = 0; i <= L; ++i) root[i] = i;
  auto find = [&](int i) {
    while (root[i] != i) i = root[i] = root[root[i]];
    return i;
  };
  std::vector<bool> in_tree(static_cast<std::size_t>(NJ), false);
  for (int j : order) {
    const int a = find(g.joints[j].ir), b = find(g.joints[j].it);
    if (a == b) continue;
    root[a] = b;
    in_tree[j] = true;
  }
  for (bool grew = true; grew;) {
    grew = false;
    for (int j = 0; j < NJ; ++j) {
      const ClosedLinkJoint& jt = g.joints[j];
      if (!in_tree[j] || tree_joint[j] >= 0) continue;
      const bool a_in = link_joint[jt.ir] >= 0, b_in = link_joint[jt.it] >= 0;
      if (a_in == b_in) continue;
      const bool forward = a_in;
      const int parent_link = forward ? jt.ir : jt.it, child_link = forward ? jt.it : jt.ir;
      const SE3& F_parent = forward ? jt.frame_ir : jt.frame_it;
      const SE3& F_child = forward ? jt.frame_it : jt.frame_ir;
      const SE3 placement = parent_link == 0 ? F_parent : com_in_joint[parent_link] * F_parent;
      const Eigen::Vector3d axis = forward ? jt.axis : Eigen::Vector3d(-jt.axis);
      const int tj = tree.add_joint(link_joint[parent_link], JointModelTpl<double>::make(JointType::Revolute, axis),
                                    placement, jt.name);
      com_in_joint[child_link] = F_child.inverse();
      const SE3& T = com_in_joint[child_link];
      tree.append_body(tj, Inertia(g.links[child_link].mass, T.p, T.R * g.links[child_link].inertia * T.R.transpose()));
      tree_joint[j] = tj;
      link_joint[child_link] = tj;
      grew = true;
    }
  }
  rotor_damping = Eigen::VectorXd::Zero(tree.nv);
  com_frame.assign(static_cast<std::size_t>(L + 1), 0);
  for (int i = 1; i <= L; ++i) {
    FrameTpl<double> f;
    f.name = g.links[i].name;
    f.parent_joint = link_joint[i];
    f.parent_frame = 0;
    f.placement = com_in_joint[i];
    f.type = FrameType::Body;
    com_frame[i] = tree.add_frame(f);
  }
  auto frame_on = [&](const std::string& nm, int link, const SE3& F) {
    FrameTpl<double> f;
    f.name = nm;
    f.parent_joint = link_joint[link];
    f.placement = link == 0 ? F : com_in_joint[link] * F;
    f.type = FrameType::Operational;
    return tree.add_frame(f);
  };
  for (const ClosedLinkFrame& fr : g.frames) frame.push_back(frame_on(fr.name, fr.link, fr.placement));
  for (int j = 0; j < NJ; ++j) {
    const ClosedLinkJoint& jt = g.joints[j];
    if (tree_joint[j] >= 0) {
      const int iv = tree.joints[tree_joint[j]].idx_v;
      (jt.params.drive != DriveType::Passive ? actuated : passive).push_back(iv);
      // the rotor of a gear joint: in the compliant model its kinetic energy is 1/2 I_a theta_dot^2
      // (no coupling to the link carrying it, closed_chain/closed_link_dynamics.hpp); with
      // theta = N q that is the tree's armature N^2 I_a
      if (jt.params.drive == DriveType::Gear) {
        const double N = jt.params.gear_ratio;
        tree.armature[iv] = N * N * jt.axis.dot(jt.params.rotor_inertia * jt.axis);
        rotor_damping[iv] = N * N * jt.params.rotor_damping;
      }
      continue;
    }
    if (jt.params.drive != DriveType::Passive)
      throw ModelError("joint '" + jt.name + "' is actuated but closes a loop of the rigid model: the actuated "
                       "joints form a loop by themselves, so no spanning tree holds them all");
    LoopClosure lc;
    lc.name = jt.name;
    lc.graph_joint = j;
    lc.frame_a = frame_on(jt.name + "/ir", jt.ir, jt.frame_ir);
    lc.frame_b = frame_on(jt.name + "/it", jt.it, jt.frame_it);
    lc.axis = jt.axis;
    complete_basis(jt.axis, lc.u1, lc.u2);
    loops.push_back(lc);
  }
  std::sort(passive.begin(), passive.end());
  tree_dual = tree.cast<Dual>();
}

}  // namespace flexdyn
