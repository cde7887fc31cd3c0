// Fixed-size Eigen types used throughout, templated on the scalar.
// Spatial vectors are 6-vectors, linear part first:
//   motion  m = [v; w]  (linear velocity of the frame origin, angular velocity)
//   force   f = [f; n]  (force, moment about the frame origin)
#pragma once
#include <vector>

#include <Eigen/Core>
#include <Eigen/StdVector>

namespace flexdyn {

template <typename S> using Vector3 = Eigen::Matrix<S, 3, 1>;
template <typename S> using Matrix3 = Eigen::Matrix<S, 3, 3>;
template <typename S> using Vector6 = Eigen::Matrix<S, 6, 1>;
template <typename S> using Matrix6 = Eigen::Matrix<S, 6, 6>;
template <typename S> using VectorX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S> using MatrixX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <typename S> using Matrix6X = Eigen::Matrix<S, 6, Eigen::Dynamic>;

/// std::vector of fixed-size Eigen objects, correctly aligned.
template <typename T> using AlignedVector = std::vector<T, Eigen::aligned_allocator<T>>;

/// Skew-symmetric matrix [a x] with [a x] b = a x b.
template <typename S>
inline Matrix3<S> skew(const Vector3<S>& a) {
  Matrix3<S> m;
  m << S(0), -a[2], a[1], a[2], S(0), -a[0], -a[1], a[0], S(0);
  return m;
}

}  // namespace flexdyn
