// Block-banded matrices and their block LU (see block_band_lu.hpp). The kernels are templated on
// the block size so that the compliant chain's 7 x 7 blocks use Eigen's fixed-size code.
#include "block_band_lu.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace flexdyn {
namespace detail {

BlockBandMatrix::BlockBandMatrix(int blocks, int block_size, int kl, int ku)
    : nb_(blocks), b_(block_size), kl_(kl), ku_(ku),
      data_(static_cast<std::size_t>(blocks) * static_cast<std::size_t>(kl + ku + 1) *
                static_cast<std::size_t>(block_size * block_size),
            0.0) {}

void BlockBandMatrix::set_zero() { std::fill(data_.begin(), data_.end(), 0.0); }

namespace {

template <int B>
using Block = Eigen::Map<Eigen::Matrix<double, B, B>>;
template <int B>
using ConstBlock = Eigen::Map<const Eigen::Matrix<double, B, B>>;
template <int B>
using Segment = Eigen::Map<Eigen::Matrix<double, B, 1>>;
template <int B>
using ConstSegment = Eigen::Map<const Eigen::Matrix<double, B, 1>>;

template <int B>
void multiply_impl(const BlockBandMatrix& a, const double* x, double* y) {
  const int nb = a.blocks(), b = a.block_size();
  for (int I = 0; I < nb; ++I) {
    Segment<B> yi(y + I * b, b);
    yi.setZero();
    for (int J = std::max(0, I - a.lower()); J <= std::min(nb - 1, I + a.upper()); ++J)
      yi.noalias() += ConstBlock<B>(a.block(I, J), b, b) * ConstSegment<B>(x + J * b, b);
  }
}

template <int B>
bool factor_impl(BlockBandMatrix& a) {
  const int nb = a.blocks(), b = a.block_size(), kl = a.lower(), ku = a.upper();
  Eigen::Matrix<double, B, B> L(b, b);
  for (int k = 0; k < nb; ++k) {
    Block<B> d(a.block(k, k), b, b);
    const Eigen::PartialPivLU<Eigen::Matrix<double, B, B>> lu(d);
    const auto pivots = lu.matrixLU().diagonal().cwiseAbs();
    const double largest = pivots.maxCoeff(), smallest = pivots.minCoeff();
    if (!std::isfinite(largest) || !(smallest > 1e-14 * largest)) return false;
    d = lu.inverse();  // U_kk^-1 (the solves multiply by it)
    for (int i = k + 1; i <= std::min(nb - 1, k + kl); ++i) {
      Block<B> lik(a.block(i, k), b, b);
      L.noalias() = lik * d;  // L_ik = A_ik U_kk^-1
      lik = L;
      for (int j = k + 1; j <= std::min(nb - 1, k + ku); ++j)
        Block<B>(a.block(i, j), b, b).noalias() -= L * ConstBlock<B>(a.block(k, j), b, b);
    }
  }
  return true;
}

template <int B>
void solve_impl(const BlockBandMatrix& a, double* x) {
  const int nb = a.blocks(), b = a.block_size(), kl = a.lower(), ku = a.upper();
  for (int i = 0; i < nb; ++i) {  // L y = x
    Segment<B> xi(x + i * b, b);
    for (int k = std::max(0, i - kl); k < i; ++k)
      xi.noalias() -= ConstBlock<B>(a.block(i, k), b, b) * ConstSegment<B>(x + k * b, b);
  }
  Eigen::Matrix<double, B, 1> r(b);
  for (int i = nb - 1; i >= 0; --i) {  // U x = y
    r = Segment<B>(x + i * b, b);
    for (int j = i + 1; j <= std::min(nb - 1, i + ku); ++j)
      r.noalias() -= ConstBlock<B>(a.block(i, j), b, b) * ConstSegment<B>(x + j * b, b);
    Segment<B>(x + i * b, b).noalias() = ConstBlock<B>(a.block(i, i), b, b) * r;
  }
}

}  // namespace

void BlockBandMatrix::multiply(const double* x, double* y) const {
  if (b_ == 7) multiply_impl<7>(*this, x, y);
  else multiply_impl<Eigen::Dynamic>(*this, x, y);
}

bool block_band_factor(BlockBandMatrix& a) {
  return a.block_size() == 7 ? factor_impl<7>(a) : factor_impl<Eigen::Dynamic>(a);
}

void block_band_solve(const BlockBandMatrix& lu, double* x) {
  if (lu.block_size() == 7) solve_impl<7>(lu, x);
  else solve_impl<Eigen::Dynamic>(lu, x);
}

}  // namespace detail
}  // namespace flexdyn
