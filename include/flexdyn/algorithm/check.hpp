// Argument checks shared by the algorithms: sizes, and a Data that fits its Model.
#pragma once
#include <cmath>
#include <string>

#include "flexdyn/model/data.hpp"

namespace flexdyn {

/// Vector argument type of the double algorithms.
using VecRefD = ModelTpl<double>::ConstVectorRef;

namespace detail {

template <typename S, typename V>
inline void check_size(const Eigen::MatrixBase<V>& x, Eigen::Index expected, const char* what,
                       const char* fn) {
  if (x.size() != expected)
    throw ArgumentError(std::string(fn) + ": " + what + " has size " + std::to_string(x.size()) +
                        ", expected " + std::to_string(expected));
  for (Eigen::Index k = 0; k < x.size(); ++k)
    if (!std::isfinite(value_of(x[k])))
      throw ArgumentError(std::string(fn) + ": " + what + "[" + std::to_string(k) + "] = " +
                          std::to_string(value_of(x[k])) + " is not finite");
}

template <typename S>
inline void check_forces(const AlignedVector<Vector6<S>>& fext, const char* fn) {
  for (std::size_t i = 0; i < fext.size(); ++i)
    for (int k = 0; k < 6; ++k)
      if (!std::isfinite(value_of(fext[i][k])))
        throw ArgumentError(std::string(fn) + ": fext[" + std::to_string(i) + "][" + std::to_string(k) +
                            "] is not finite");
}

/// Finite inputs can still overflow (v = 1e200 squares to inf): a result with a non-finite entry
/// is an ArgumentError naming the function, never a value. Costs one comparison per entry.
template <typename V>
inline void check_result(const Eigen::MatrixBase<V>& x, const char* what, const char* fn) {
  for (Eigen::Index c = 0; c < x.cols(); ++c)
    for (Eigen::Index r = 0; r < x.rows(); ++r)
      if (!std::isfinite(value_of(x(r, c))))
        throw ArgumentError(std::string(fn) + ": the result " + what +
                            " has non-finite entries although the inputs are finite: they are too large for double "
                            "precision (a velocity of 1e200 squares to infinity)");
}

/// The model's armature (model/model.hpp): one entry per coordinate of v, finite and >= 0. A
/// plain-double comparison per dof (no operation of S).
template <typename S>
inline void check_armature(const ModelTpl<S>& model, const char* fn) {
  if (model.armature.size() != model.nv)
    throw ArgumentError(std::string(fn) + ": model.armature has size " + std::to_string(model.armature.size()) +
                        ", expected nv = " + std::to_string(model.nv));
  for (Eigen::Index k = 0; k < model.armature.size(); ++k) {
    const double a = value_of(model.armature[k]);
    if (!(a >= 0) || !std::isfinite(a))
      throw ArgumentError(std::string(fn) + ": model.armature[" + std::to_string(k) + "] = " + std::to_string(a) +
                          " must be finite and >= 0");
  }
}

template <typename S>
inline void check_data(const ModelTpl<S>& model, const DataTpl<S>& data, const char* fn) {
  if (!data.fits(model))
    throw ArgumentError(std::string(fn) +
                        ": data was not created for this model (use model.create_data() / Data(model))");
  check_armature(model, fn);
}

}  // namespace detail
}  // namespace flexdyn
