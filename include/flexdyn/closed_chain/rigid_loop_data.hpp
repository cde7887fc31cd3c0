// Scratch and results of the rigid-loop algorithms (closed_chain/loop_closure.hpp,
// closed_chain/constrained_dynamics.hpp) for one RigidLoopModel, and their options.
#pragma once
#include "flexdyn/closed_chain/rigid_loop_model.hpp"
#include "flexdyn/model/data.hpp"
#include "flexdyn/scalar/dual.hpp"

namespace flexdyn {

struct LoopOptions {
  double tolerance = 1e-12;      ///< on max |phi| (m and rad)
  int max_iterations = 100;
  double rank_tolerance = 1e-9;  ///< relative singular-value threshold
  /// Baumgarte stabilisation of constrained_forward_dynamics: J a = -J_dot v - 2 alpha J v - beta^2 phi
  /// (zero by default; simulations project onto the constraints instead).
  double baumgarte_alpha = 0, baumgarte_beta = 0;
};

struct RigidLoopData {
  Data tree;
  DataTpl<Dual> tree_dual;
  Eigen::MatrixXd J;        ///< nc x nv constraint Jacobian (last evaluated)
  Eigen::MatrixXd Jframe;   ///< 6 x nv
  // results
  Eigen::VectorXd ddq;      ///< tree accelerations (constrained_forward_dynamics, loop_inverse_dynamics)
  Eigen::VectorXd lambda;   ///< constraint forces (nc; minimum norm where rows are redundant)
  int rank = 0;             ///< rank of the constraint Jacobian (constrained_forward_dynamics)
  Eigen::VectorXd q, v;     ///< the assembled tree motion (loop_inverse_dynamics)
  Eigen::VectorXd u;        ///< actuator torques, one per actuated joint (loop_inverse_dynamics)

  explicit RigidLoopData(const RigidLoopModel& m)
      : tree(m.tree), tree_dual(m.tree_dual), J(m.nc(), m.nv()), Jframe(6, m.nv()),
        ddq(Eigen::VectorXd::Zero(m.nv())), lambda(Eigen::VectorXd::Zero(m.nc())),
        q(Eigen::VectorXd::Zero(m.tree.nq)), v(Eigen::VectorXd::Zero(m.nv())),
        u(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.actuated.size()))) {}
  /// True when this data was made for a model of this shape.
  bool fits(const RigidLoopModel& m) const { return tree.fits(m.tree) && Jframe.cols() == m.nv() && J.rows() == m.nc(); }
};

}  // namespace flexdyn
