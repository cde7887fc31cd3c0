// SUNDIALS' serial vector operations over Eigen maps (serial_vector_ops.hpp). Each follows the
// definition in SUNDIALS' N_Vector documentation (the same arithmetic, vectorised).
#include "serial_vector_ops.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace flexdyn {
namespace detail {
namespace {

using Map = Eigen::Map<Eigen::ArrayXd>;

Map a(N_Vector v) { return Map(NV_DATA_S(v), static_cast<Eigen::Index>(NV_LENGTH_S(v))); }

void linear_sum(sunrealtype s, N_Vector x, sunrealtype t, N_Vector y, N_Vector z) { a(z) = s * a(x) + t * a(y); }
void constant(sunrealtype c, N_Vector z) { a(z).setConstant(c); }
void prod(N_Vector x, N_Vector y, N_Vector z) { a(z) = a(x) * a(y); }
void div(N_Vector x, N_Vector y, N_Vector z) { a(z) = a(x) / a(y); }
void scale(sunrealtype c, N_Vector x, N_Vector z) { a(z) = c * a(x); }
void abs(N_Vector x, N_Vector z) { a(z) = a(x).abs(); }
void inv(N_Vector x, N_Vector z) { a(z) = a(x).inverse(); }
void add_const(N_Vector x, sunrealtype b, N_Vector z) { a(z) = a(x) + b; }
sunrealtype dot(N_Vector x, N_Vector y) { return (a(x) * a(y)).sum(); }
sunrealtype max_norm(N_Vector x) { return NV_LENGTH_S(x) ? a(x).abs().maxCoeff() : 0.0; }
sunrealtype wsqrsum(N_Vector x, N_Vector w) { return (a(x) * a(w)).square().sum(); }
sunrealtype wsqrsum_mask(N_Vector x, N_Vector w, N_Vector id) {
  return (a(id) > 0).select((a(x) * a(w)).square(), 0.0).sum();
}
sunrealtype wrms(N_Vector x, N_Vector w) { return std::sqrt(wsqrsum(x, w) / static_cast<double>(NV_LENGTH_S(x))); }
sunrealtype wrms_mask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(wsqrsum_mask(x, w, id) / static_cast<double>(NV_LENGTH_S(x)));
}
sunrealtype min(N_Vector x) { return NV_LENGTH_S(x) ? a(x).minCoeff() : 0.0; }
sunrealtype wl2(N_Vector x, N_Vector w) { return std::sqrt(wsqrsum(x, w)); }
sunrealtype l1(N_Vector x) { return a(x).abs().sum(); }
void compare(sunrealtype c, N_Vector x, N_Vector z) { a(z) = (a(x).abs() >= c).cast<double>(); }
sunbooleantype inv_test(N_Vector x, N_Vector z) {
  const bool ok = (a(x) != 0.0).all();
  a(z) = (a(x) != 0.0).select(a(x).inverse(), a(z));
  return ok ? SUNTRUE : SUNFALSE;
}
sunrealtype min_quotient(N_Vector num, N_Vector denom) {
  sunrealtype m = BIG_REAL;
  const Map n = a(num), d = a(denom);
  for (Eigen::Index i = 0; i < n.size(); ++i)
    if (d[i] != 0.0) m = std::min(m, n[i] / d[i]);
  return m;
}
sunbooleantype constr_mask(N_Vector c, N_Vector x, N_Vector m) {
  // SUNDIALS: c_i = +-2: x_i must be > 0 (< 0); c_i = +-1: >= 0 (<= 0); m_i = 1 where violated
  bool ok = true;
  const Map cc = a(c), xx = a(x);
  Map mm = a(m);
  for (Eigen::Index i = 0; i < cc.size(); ++i) {
    const double ci = cc[i], xi = xx[i];
    const bool bad = (std::abs(ci) > 1.5 && ci * xi <= 0) || (std::abs(ci) > 0.5 && ci * xi < 0);
    mm[i] = bad ? 1.0 : 0.0;
    ok = ok && !bad;
  }
  return ok ? SUNTRUE : SUNFALSE;
}

int linear_combination(int nv, sunrealtype* c, N_Vector* X, N_Vector z) {
  // z may be X[0] (SUNDIALS allows it): accumulate into z after its own term
  if (X[0] == z) {
    a(z) *= c[0];
  } else {
    a(z) = c[0] * a(X[0]);
  }
  for (int k = 1; k < nv; ++k) a(z) += c[k] * a(X[k]);
  return 0;
}
int scale_add_multi(int nv, sunrealtype* c, N_Vector x, N_Vector* Y, N_Vector* Z) {
  for (int k = 0; k < nv; ++k) a(Z[k]) = c[k] * a(x) + a(Y[k]);
  return 0;
}
int dot_multi(int nv, N_Vector x, N_Vector* Y, sunrealtype* d) {
  for (int k = 0; k < nv; ++k) d[k] = dot(x, Y[k]);
  return 0;
}

}  // namespace

void use_optimised_serial_ops(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linear_sum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = abs;
  o->nvinv = inv;
  o->nvaddconst = add_const;
  o->nvdotprod = dot;
  o->nvmaxnorm = max_norm;
  o->nvwrmsnorm = wrms;
  o->nvwrmsnormmask = wrms_mask;
  o->nvmin = min;
  o->nvwl2norm = wl2;
  o->nvl1norm = l1;
  o->nvcompare = compare;
  o->nvinvtest = inv_test;
  o->nvconstrmask = constr_mask;
  o->nvminquotient = min_quotient;
  o->nvlinearcombination = linear_combination;
  o->nvscaleaddmulti = scale_add_multi;
  o->nvdotprodmulti = dot_multi;
  // the local reductions (serial: the same as the global ones)
  o->nvdotprodlocal = dot;
  o->nvmaxnormlocal = max_norm;
  o->nvminlocal = min;
  o->nvl1normlocal = l1;
  o->nvinvtestlocal = inv_test;
  o->nvconstrmasklocal = constr_mask;
  o->nvminquotientlocal = min_quotient;
  o->nvwsqrsumlocal = wsqrsum;
  o->nvwsqrsummasklocal = wsqrsum_mask;
  // the vector-array operations fall back to loops over the ones above
  o->nvlinearsumvectorarray = nullptr;
  o->nvscalevectorarray = nullptr;
  o->nvconstvectorarray = nullptr;
  o->nvwrmsnormvectorarray = nullptr;
  o->nvwrmsnormmaskvectorarray = nullptr;
  o->nvscaleaddmultivectorarray = nullptr;
  o->nvlinearcombinationvectorarray = nullptr;
}

}  // namespace detail
}  // namespace flexdyn
