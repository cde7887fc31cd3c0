// An operation-counting scalar: behaves like double and records every
// floating-point operation performed on it, by kind. The operation-count
// benches run the real algorithms with this type (no hand-written formulas).
#pragma once
#include <cmath>
#include <cstdint>
#include <ostream>

#include <Eigen/Core>

#include "flexdyn/scalar/scalar_traits.hpp"

namespace flexdyn {

/// Numbers of floating-point operations, by kind.
struct OpCounts {
  std::uint64_t add = 0;      ///< a + b
  std::uint64_t sub = 0;      ///< a - b
  std::uint64_t mul = 0;      ///< a * b
  std::uint64_t div = 0;      ///< a / b
  std::uint64_t sqrt = 0;     ///< sqrt(a)
  std::uint64_t trig = 0;     ///< sin, cos, tan
  std::uint64_t invtrig = 0;  ///< asin, acos, atan, atan2
  std::uint64_t neg = 0;      ///< -a (sign flips; not in the seed's tables)
  std::uint64_t other = 0;    ///< exp, log, pow
  std::uint64_t cmp = 0;      ///< comparisons (branches; not floating-point work)

  /// Additions and subtractions together, as the seed's tables count "+".
  std::uint64_t additive() const { return add + sub; }
  OpCounts operator-(const OpCounts& o) const {
    OpCounts r;
    r.add = add - o.add; r.sub = sub - o.sub; r.mul = mul - o.mul; r.div = div - o.div;
    r.sqrt = sqrt - o.sqrt; r.trig = trig - o.trig; r.invtrig = invtrig - o.invtrig;
    r.neg = neg - o.neg; r.other = other - o.other; r.cmp = cmp - o.cmp;
    return r;
  }
  bool operator==(const OpCounts& o) const {
    return add == o.add && sub == o.sub && mul == o.mul && div == o.div && sqrt == o.sqrt &&
           trig == o.trig && invtrig == o.invtrig && neg == o.neg && other == o.other &&
           cmp == o.cmp;
  }
};

inline std::ostream& operator<<(std::ostream& os, const OpCounts& c) {
  return os << "{+ " << c.add << ", - " << c.sub << ", * " << c.mul << ", / " << c.div
            << ", sqrt " << c.sqrt << ", trig " << c.trig << ", invtrig " << c.invtrig << "}";
}

/// The counters of the calling thread.
inline OpCounts& op_counts() {
  static thread_local OpCounts counts;
  return counts;
}

/// Counts the operations performed between its construction and `counts()`.
class OpCountScope {
 public:
  OpCountScope() : start_(op_counts()) {}
  OpCounts counts() const { return op_counts() - start_; }

 private:
  OpCounts start_;
};

/// A double that counts the operations done on it (see OpCounts).
class Counted {
 public:
  Counted() = default;
  Counted(double v) : v_(v) {}  // NOLINT: implicit like a double literal
  template <typename I, typename = std::enable_if_t<std::is_integral<I>::value>>
  Counted(I v) : v_(static_cast<double>(v)) {}  // NOLINT

  double value() const { return v_; }
  explicit operator double() const { return v_; }

  Counted& operator+=(const Counted& o) { ++op_counts().add; v_ += o.v_; return *this; }
  Counted& operator-=(const Counted& o) { ++op_counts().sub; v_ -= o.v_; return *this; }
  Counted& operator*=(const Counted& o) { ++op_counts().mul; v_ *= o.v_; return *this; }
  Counted& operator/=(const Counted& o) { ++op_counts().div; v_ /= o.v_; return *this; }
  Counted operator-() const { ++op_counts().neg; return Counted(-v_); }
  Counted operator+() const { return *this; }

  friend Counted operator+(Counted a, const Counted& b) { return a += b; }
  friend Counted operator-(Counted a, const Counted& b) { return a -= b; }
  friend Counted operator*(Counted a, const Counted& b) { return a *= b; }
  friend Counted operator/(Counted a, const Counted& b) { return a /= b; }

#define FLEXDYN_COUNTED_CMP(op)                                   \
  friend bool operator op(const Counted& a, const Counted& b) {   \
    ++op_counts().cmp;                                            \
    return a.v_ op b.v_;                                          \
  }
  FLEXDYN_COUNTED_CMP(<)
  FLEXDYN_COUNTED_CMP(<=)
  FLEXDYN_COUNTED_CMP(>)
  FLEXDYN_COUNTED_CMP(>=)
  FLEXDYN_COUNTED_CMP(==)
  FLEXDYN_COUNTED_CMP(!=)
#undef FLEXDYN_COUNTED_CMP

 private:
  double v_ = 0.0;
};

inline double value_of(const Counted& x) { return x.value(); }

inline Counted sqrt(const Counted& x) { ++op_counts().sqrt; return std::sqrt(x.value()); }
inline Counted sin(const Counted& x) { ++op_counts().trig; return std::sin(x.value()); }
inline Counted cos(const Counted& x) { ++op_counts().trig; return std::cos(x.value()); }
inline Counted tan(const Counted& x) { ++op_counts().trig; return std::tan(x.value()); }
inline Counted asin(const Counted& x) { ++op_counts().invtrig; return std::asin(x.value()); }
inline Counted acos(const Counted& x) { ++op_counts().invtrig; return std::acos(x.value()); }
inline Counted atan(const Counted& x) { ++op_counts().invtrig; return std::atan(x.value()); }
inline Counted atan2(const Counted& y, const Counted& x) {
  ++op_counts().invtrig;
  return std::atan2(y.value(), x.value());
}
inline Counted exp(const Counted& x) { ++op_counts().other; return std::exp(x.value()); }
inline Counted log(const Counted& x) { ++op_counts().other; return std::log(x.value()); }
inline Counted pow(const Counted& x, const Counted& y) {
  ++op_counts().other;
  return std::pow(x.value(), y.value());
}
inline Counted abs(const Counted& x) { return std::abs(x.value()); }  // a sign test, not counted
inline Counted fabs(const Counted& x) { return std::abs(x.value()); }
inline bool isfinite(const Counted& x) { return std::isfinite(x.value()); }
inline bool isnan(const Counted& x) { return std::isnan(x.value()); }
inline bool isinf(const Counted& x) { return std::isinf(x.value()); }
inline std::ostream& operator<<(std::ostream& os, const Counted& x) { return os << x.value(); }

}  // namespace flexdyn

namespace Eigen {
template <>
struct NumTraits<flexdyn::Counted> : GenericNumTraits<flexdyn::Counted> {
  using Real = flexdyn::Counted;
  using NonInteger = flexdyn::Counted;
  using Nested = flexdyn::Counted;
  using Literal = flexdyn::Counted;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
  static inline Real epsilon() { return std::numeric_limits<double>::epsilon(); }
  static inline Real dummy_precision() { return 1e-12; }
  static inline Real highest() { return std::numeric_limits<double>::max(); }
  static inline Real lowest() { return std::numeric_limits<double>::lowest(); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<flexdyn::Counted, double, BinaryOp> {
  using ReturnType = flexdyn::Counted;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, flexdyn::Counted, BinaryOp> {
  using ReturnType = flexdyn::Counted;
};
}  // namespace Eigen
