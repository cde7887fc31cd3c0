// Constant 3-vectors and 3x3 matrices of a model (placements, joint axes,
// inertias, stiffnesses) whose exact zeros and ones are found once, when the
// model is built. Products with them skip a zero entry and do not multiply by
// +-1, so an algorithm written once for general geometry performs the work of
// code specialised for the structure at hand (Denavit-Hartenberg frames, axes
// along a coordinate axis, diagonal inertia and stiffness), and the counting
// scalar sees exactly that work.
#pragma once
#include <array>
#include <cmath>

#include "flexdyn/scalar/scalar_traits.hpp"

namespace flexdyn {

namespace detail {

/// Kind of a constant entry: 0 (exact zero), +1, -1, or 2 (any other value).
inline signed char entry_kind(double x) {
  if (x == 0.0) return 0;
  if (x == 1.0) return 1;
  if (x == -1.0) return -1;
  return 2;
}

/// Snaps round-off of structural zeros and ones (|x| or |x -+ 1| below tol) to the exact value.
inline double snap(double x, double tol) {
  if (std::abs(x) < tol) return 0.0;
  if (std::abs(x - 1.0) < tol) return 1.0;
  if (std::abs(x + 1.0) < tol) return -1.0;
  return x;
}

/// Accumulates sum_k c_k x_k term by term, skipping zero constants and not multiplying by +-1.
template <typename S>
class SparseSum {
 public:
  void add(double c, signed char kind, const S& x) {
    if (kind == 0) return;
    if (!set_) {
      value_ = kind == 1 ? x : kind == -1 ? S(-x) : S(S(c) * x);
      set_ = true;
    } else if (kind == 1) {
      value_ += x;
    } else if (kind == -1) {
      value_ -= x;
    } else {
      value_ += S(c) * x;
    }
  }
  S value() const { return set_ ? value_ : S(0); }

 private:
  S value_ = S(0);
  bool set_ = false;
};

}  // namespace detail

struct ConstVec3 {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  std::array<signed char, 3> kind{{0, 0, 0}};

  ConstVec3() = default;
  explicit ConstVec3(const Eigen::Vector3d& x, double tol = 1e-14) {
    for (int i = 0; i < 3; ++i) {
      v[i] = detail::snap(x[i], tol);
      kind[static_cast<std::size_t>(i)] = detail::entry_kind(v[i]);
    }
  }
  bool is_zero() const { return kind[0] == 0 && kind[1] == 0 && kind[2] == 0; }

  /// c x w
  template <typename S>
  Vector3<S> cross(const Vector3<S>& w) const {
    return Vector3<S>(term(1, w[2], 2, w[1]), term(2, w[0], 0, w[2]), term(0, w[1], 1, w[0]));
  }
  /// c + w
  template <typename S>
  Vector3<S> plus(const Vector3<S>& w) const {
    Vector3<S> r = w;
    for (int i = 0; i < 3; ++i)
      if (kind[static_cast<std::size_t>(i)] != 0) r[i] += S(v[i]);
    return r;
  }
  /// c . w
  template <typename S>
  S dot(const Vector3<S>& w) const {
    detail::SparseSum<S> s;
    for (int i = 0; i < 3; ++i) s.add(v[i], kind[static_cast<std::size_t>(i)], w[i]);
    return s.value();
  }
  /// c * x (vector times scalar)
  template <typename S>
  Vector3<S> scaled(const S& x) const {
    Vector3<S> r;
    for (int i = 0; i < 3; ++i) {
      detail::SparseSum<S> s;
      s.add(v[i], kind[static_cast<std::size_t>(i)], x);
      r[i] = s.value();
    }
    return r;
  }

 private:
  // c_i a - c_j b
  template <typename S>
  S term(int i, const S& a, int j, const S& b) const {
    detail::SparseSum<S> s;
    s.add(v[i], kind[static_cast<std::size_t>(i)], a);
    s.add(-v[j], detail::entry_kind(-v[j]), b);
    return s.value();
  }
};

struct ConstMat3 {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  std::array<signed char, 9> kind{};

  ConstMat3() = default;
  explicit ConstMat3(const Eigen::Matrix3d& x, double tol = 1e-14) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        m(r, c) = detail::snap(x(r, c), tol);
        kind[static_cast<std::size_t>(3 * r + c)] = detail::entry_kind(m(r, c));
      }
  }

  /// M w
  template <typename S>
  Vector3<S> operator*(const Vector3<S>& w) const {
    Vector3<S> r;
    for (int i = 0; i < 3; ++i) {
      detail::SparseSum<S> s;
      for (int j = 0; j < 3; ++j) s.add(m(i, j), kind[static_cast<std::size_t>(3 * i + j)], w[j]);
      r[i] = s.value();
    }
    return r;
  }
  /// M^T w
  template <typename S>
  Vector3<S> transpose_times(const Vector3<S>& w) const {
    Vector3<S> r;
    for (int i = 0; i < 3; ++i) {
      detail::SparseSum<S> s;
      for (int j = 0; j < 3; ++j) s.add(m(j, i), kind[static_cast<std::size_t>(3 * j + i)], w[j]);
      r[i] = s.value();
    }
    return r;
  }
  /// Column k as a constant vector.
  ConstVec3 col(int k) const { return ConstVec3(m.col(k)); }
};

}  // namespace flexdyn
