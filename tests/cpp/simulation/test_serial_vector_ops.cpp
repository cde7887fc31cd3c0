// flexdyn's serial vector kernels (src/simulation/integrators/serial_vector_ops.hpp) against
// SUNDIALS' own serial implementation, operation by operation, on vectors with odd lengths (the
// vectorised loops' tails), zeros and signs mixed.
#include <catch2/catch.hpp>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <random>
#include <vector>

#include "simulation/integrators/serial_vector_ops.hpp"
#include "simulation/integrators/sundials_support.hpp"

namespace {

struct Vectors {
  SUNContext ctx = nullptr;
  std::vector<N_Vector> ours, theirs;  // the same values, flexdyn's kernels and SUNDIALS'
  Vectors(int n, int count, unsigned seed) {
    ctx = flexdyn::detail::sundials_context();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    N_Vector base = N_VNew_Serial(n, ctx);
    flexdyn::detail::use_optimised_serial_ops(base);
    for (int k = 0; k < count; ++k) {
      N_Vector a = N_VClone(base), b = N_VNew_Serial(n, ctx);  // a: a clone inherits the kernels
      for (int i = 0; i < n; ++i) NV_Ith_S(a, i) = NV_Ith_S(b, i) = (i % 7 == 3 && k == 1) ? 0.0 : u(rng);
      ours.push_back(a);
      theirs.push_back(b);
    }
    N_VDestroy(base);
  }
  ~Vectors() {
    for (auto* v : ours) N_VDestroy(v);
    for (auto* v : theirs) N_VDestroy(v);
    SUNContext_Free(&ctx);
  }
  void require_equal(int k) const {
    for (sunindextype i = 0; i < NV_LENGTH_S(ours[k]); ++i)
      REQUIRE(NV_Ith_S(ours[k], i) == Approx(NV_Ith_S(theirs[k], i)).epsilon(1e-14).margin(1e-300));
  }
};

}  // namespace

TEST_CASE("flexdyn's serial vector kernels give SUNDIALS' results", "[simulation][vector]") {
  for (int n : {1, 7, 37, 1000}) {
    Vectors v(n, 6, 17u + static_cast<unsigned>(n));
    auto& O = v.ours;
    auto& T = v.theirs;
    INFO("length " << n);
    REQUIRE(O[0]->ops->nvlinearsum != T[0]->ops->nvlinearsum);  // the clone carries flexdyn's kernels
    N_VLinearSum(0.3, O[0], -1.7, O[2], O[5]);
    N_VLinearSum(0.3, T[0], -1.7, T[2], T[5]);
    v.require_equal(5);
    N_VLinearSum(1.0, O[0], 1.0, O[5], O[5]);  // in place
    N_VLinearSum(1.0, T[0], 1.0, T[5], T[5]);
    v.require_equal(5);
    N_VProd(O[0], O[2], O[3]);
    N_VProd(T[0], T[2], T[3]);
    v.require_equal(3);
    N_VDiv(O[0], O[2], O[3]);
    N_VDiv(T[0], T[2], T[3]);
    v.require_equal(3);
    N_VScale(-2.5, O[2], O[4]);
    N_VScale(-2.5, T[2], T[4]);
    v.require_equal(4);
    N_VAbs(O[4], O[4]);
    N_VAbs(T[4], T[4]);
    v.require_equal(4);
    N_VInv(O[4], O[3]);
    N_VInv(T[4], T[3]);
    v.require_equal(3);
    N_VAddConst(O[0], 0.25, O[3]);
    N_VAddConst(T[0], 0.25, T[3]);
    v.require_equal(3);
    CHECK(N_VDotProd(O[0], O[2]) == Approx(N_VDotProd(T[0], T[2])).epsilon(1e-13));
    CHECK(N_VMaxNorm(O[2]) == N_VMaxNorm(T[2]));
    CHECK(N_VMin(O[2]) == N_VMin(T[2]));
    CHECK(N_VWrmsNorm(O[0], O[4]) == Approx(N_VWrmsNorm(T[0], T[4])).epsilon(1e-13));
    CHECK(N_VWrmsNormMask(O[0], O[4], O[2]) == Approx(N_VWrmsNormMask(T[0], T[4], T[2])).epsilon(1e-13));
    CHECK(N_VWL2Norm(O[0], O[4]) == Approx(N_VWL2Norm(T[0], T[4])).epsilon(1e-13));
    CHECK(N_VL1Norm(O[0]) == Approx(N_VL1Norm(T[0])).epsilon(1e-13));
    N_VCompare(0.8, O[0], O[3]);
    N_VCompare(0.8, T[0], T[3]);
    v.require_equal(3);
    // O[1] has zeros (n >= 4): the inverse test fails, as SUNDIALS'
    CHECK(N_VInvTest(O[1], O[3]) == N_VInvTest(T[1], T[3]));
    N_VInvTest(O[0], O[3]);
    N_VInvTest(T[0], T[3]);
    v.require_equal(3);
    CHECK(N_VMinQuotient(O[0], O[1]) == Approx(N_VMinQuotient(T[0], T[1])).epsilon(1e-14));
    // constraints: c in {-2, -1, 0, 1, 2}
    for (sunindextype i = 0; i < n; ++i) NV_Ith_S(O[3], i) = NV_Ith_S(T[3], i) = static_cast<double>(i % 5) - 2.0;
    CHECK(N_VConstrMask(O[3], O[0], O[4]) == N_VConstrMask(T[3], T[0], T[4]));
    v.require_equal(4);
    // the fused operations, with the result aliasing the first vector as SUNDIALS allows
    double c[3] = {0.5, -1.25, 2.0};
    N_Vector XO[3] = {O[5], O[2], O[0]}, XT[3] = {T[5], T[2], T[0]};
    N_VLinearCombination(3, c, XO, O[5]);
    N_VLinearCombination(3, c, XT, T[5]);
    v.require_equal(5);
    N_Vector YO[2] = {O[0], O[2]}, ZO[2] = {O[3], O[4]}, YT[2] = {T[0], T[2]}, ZT[2] = {T[3], T[4]};
    N_VScaleAddMulti(2, c, O[5], YO, ZO);
    N_VScaleAddMulti(2, c, T[5], YT, ZT);
    v.require_equal(3);
    v.require_equal(4);
    double dO[2], dT[2];
    N_VDotProdMulti(2, O[5], YO, dO);
    N_VDotProdMulti(2, T[5], YT, dT);
    CHECK(dO[0] == Approx(dT[0]).epsilon(1e-13));
    CHECK(dO[1] == Approx(dT[1]).epsilon(1e-13));
    N_VConst(3.5, O[4]);
    N_VConst(3.5, T[4]);
    v.require_equal(4);
    // the vector-array operations fall back to loops over the kernels
    N_VLinearSumVectorArray(2, 2.0, YO, -1.0, ZO, ZO);
    N_VLinearSumVectorArray(2, 2.0, YT, -1.0, ZT, ZT);
    v.require_equal(3);
    v.require_equal(4);
  }
}
