// A forward-mode automatic-differentiation scalar (a dual number with one
// tangent): f(x + eps t) = f(x) + eps f'(x) t. Running an algorithm on Dual
// inputs seeded with a direction gives the exact directional derivative; a
// Jacobian takes one run per column (see autodiff_jacobian()).
#pragma once
#include <cmath>
#include <ostream>

#include <Eigen/Core>

#include "flexdyn/scalar/scalar_traits.hpp"

namespace flexdyn {

/// Dual number value + eps * derivative, eps^2 = 0.
class Dual {
 public:
  Dual() = default;
  Dual(double v) : v_(v) {}  // NOLINT: constants have zero derivative
  Dual(double v, double d) : v_(v), d_(d) {}
  template <typename I, typename = std::enable_if_t<std::is_integral<I>::value>>
  Dual(I v) : v_(static_cast<double>(v)) {}  // NOLINT

  double value() const { return v_; }
  double deriv() const { return d_; }
  explicit operator double() const { return v_; }

  Dual& operator+=(const Dual& o) { v_ += o.v_; d_ += o.d_; return *this; }
  Dual& operator-=(const Dual& o) { v_ -= o.v_; d_ -= o.d_; return *this; }
  Dual& operator*=(const Dual& o) { d_ = d_ * o.v_ + v_ * o.d_; v_ *= o.v_; return *this; }
  Dual& operator/=(const Dual& o) {
    const double inv = 1.0 / o.v_;
    v_ *= inv;
    d_ = (d_ - v_ * o.d_) * inv;
    return *this;
  }
  Dual operator-() const { return Dual(-v_, -d_); }
  Dual operator+() const { return *this; }

  friend Dual operator+(Dual a, const Dual& b) { return a += b; }
  friend Dual operator-(Dual a, const Dual& b) { return a -= b; }
  friend Dual operator*(Dual a, const Dual& b) { return a *= b; }
  friend Dual operator/(Dual a, const Dual& b) { return a /= b; }

  friend bool operator<(const Dual& a, const Dual& b) { return a.v_ < b.v_; }
  friend bool operator<=(const Dual& a, const Dual& b) { return a.v_ <= b.v_; }
  friend bool operator>(const Dual& a, const Dual& b) { return a.v_ > b.v_; }
  friend bool operator>=(const Dual& a, const Dual& b) { return a.v_ >= b.v_; }
  friend bool operator==(const Dual& a, const Dual& b) { return a.v_ == b.v_; }
  friend bool operator!=(const Dual& a, const Dual& b) { return a.v_ != b.v_; }

 private:
  double v_ = 0.0;
  double d_ = 0.0;
};

inline double value_of(const Dual& x) { return x.value(); }

inline Dual sqrt(const Dual& x) {
  const double s = std::sqrt(x.value());
  return Dual(s, s > 0 ? x.deriv() / (2.0 * s) : 0.0);
}
inline Dual sin(const Dual& x) { return Dual(std::sin(x.value()), std::cos(x.value()) * x.deriv()); }
inline Dual cos(const Dual& x) { return Dual(std::cos(x.value()), -std::sin(x.value()) * x.deriv()); }
inline Dual tan(const Dual& x) {
  const double t = std::tan(x.value());
  return Dual(t, (1.0 + t * t) * x.deriv());
}
inline Dual asin(const Dual& x) {
  return Dual(std::asin(x.value()), x.deriv() / std::sqrt(1.0 - x.value() * x.value()));
}
inline Dual acos(const Dual& x) {
  return Dual(std::acos(x.value()), -x.deriv() / std::sqrt(1.0 - x.value() * x.value()));
}
inline Dual atan(const Dual& x) {
  return Dual(std::atan(x.value()), x.deriv() / (1.0 + x.value() * x.value()));
}
inline Dual atan2(const Dual& y, const Dual& x) {
  const double r2 = x.value() * x.value() + y.value() * y.value();
  return Dual(std::atan2(y.value(), x.value()),
              r2 > 0 ? (x.value() * y.deriv() - y.value() * x.deriv()) / r2 : 0.0);
}
inline Dual exp(const Dual& x) {
  const double e = std::exp(x.value());
  return Dual(e, e * x.deriv());
}
inline Dual log(const Dual& x) { return Dual(std::log(x.value()), x.deriv() / x.value()); }
inline Dual pow(const Dual& x, const Dual& y) {
  const double p = std::pow(x.value(), y.value());
  double d = y.value() * std::pow(x.value(), y.value() - 1.0) * x.deriv();
  if (y.deriv() != 0.0) d += p * std::log(x.value()) * y.deriv();
  return Dual(p, d);
}
inline Dual abs(const Dual& x) { return x.value() < 0 ? -x : x; }
inline Dual fabs(const Dual& x) { return abs(x); }
inline bool isfinite(const Dual& x) { return std::isfinite(x.value()) && std::isfinite(x.deriv()); }
inline bool isnan(const Dual& x) { return std::isnan(x.value()) || std::isnan(x.deriv()); }
inline bool isinf(const Dual& x) { return std::isinf(x.value()); }
inline std::ostream& operator<<(std::ostream& os, const Dual& x) {
  return os << x.value() << "+" << x.deriv() << "e";
}

}  // namespace flexdyn

namespace Eigen {
template <>
struct NumTraits<flexdyn::Dual> : GenericNumTraits<flexdyn::Dual> {
  using Real = flexdyn::Dual;
  using NonInteger = flexdyn::Dual;
  using Nested = flexdyn::Dual;
  using Literal = flexdyn::Dual;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 2,
    MulCost = 3
  };
  static inline Real epsilon() { return std::numeric_limits<double>::epsilon(); }
  static inline Real dummy_precision() { return 1e-12; }
  static inline Real highest() { return std::numeric_limits<double>::max(); }
  static inline Real lowest() { return std::numeric_limits<double>::lowest(); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<flexdyn::Dual, double, BinaryOp> {
  using ReturnType = flexdyn::Dual;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, flexdyn::Dual, BinaryOp> {
  using ReturnType = flexdyn::Dual;
};
}  // namespace Eigen

namespace flexdyn {

/// Jacobian of f: R^n -> R^m at x by n forward-mode sweeps.
/// f takes an Eigen vector of Dual and returns an Eigen vector of Dual.
template <typename F>
Eigen::MatrixXd autodiff_jacobian(F&& f, const Eigen::VectorXd& x) {
  using VecD = Eigen::Matrix<Dual, Eigen::Dynamic, 1>;
  Eigen::MatrixXd J;
  VecD xd(x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    for (Eigen::Index i = 0; i < x.size(); ++i) xd[i] = Dual(x[i], i == k ? 1.0 : 0.0);
    const VecD y = f(xd);
    if (k == 0) J.resize(y.size(), x.size());
    for (Eigen::Index i = 0; i < y.size(); ++i) J(i, k) = y[i].deriv();
  }
  return J;
}

}  // namespace flexdyn
