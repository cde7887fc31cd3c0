// Partial derivatives of RNEA and ABA by forward-mode automatic
// differentiation: the algorithms run on the Dual scalar, one input
// coordinate seeded per sweep (exact to round-off, O(n) per column).
// Derivatives with respect to q are taken with respect to the coordinates of q
// (nq columns: a free flyer's quaternion components count individually).
#pragma once
#include "flexdyn/model/data.hpp"
#include "flexdyn/scalar/dual.hpp"

namespace flexdyn {

/// The Dual-scalar copy of a model and its data, made once and reused.
struct AutodiffWorkspace {
  explicit AutodiffWorkspace(const Model& model);
  ModelTpl<Dual> model;
  DataTpl<Dual> data;
};

struct RneaDerivatives {
  Eigen::MatrixXd dtau_dq;  ///< nv x nq
  Eigen::MatrixXd dtau_dv;  ///< nv x nv
  Eigen::MatrixXd dtau_da;  ///< nv x nv (the mass matrix)
};

struct AbaDerivatives {
  Eigen::MatrixXd dddq_dq;    ///< nv x nq
  Eigen::MatrixXd dddq_dv;    ///< nv x nv
  Eigen::MatrixXd dddq_dtau;  ///< nv x nv (the inverse mass matrix)
};

RneaDerivatives rnea_derivatives(AutodiffWorkspace& ws, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v, const Eigen::VectorXd& a);

AbaDerivatives aba_derivatives(AutodiffWorkspace& ws, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& v, const Eigen::VectorXd& tau);

}  // namespace flexdyn
