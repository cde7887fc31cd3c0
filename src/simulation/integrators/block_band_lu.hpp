// Internal: square matrices of B x B blocks with a block band (kl blocks below the diagonal, ku
// above), and their LU factorisation by block Gaussian elimination: partial pivoting inside the
// diagonal blocks, none between blocks, so no fill outside the band. Suited to the Newton systems
// of the compliant chain, S = M^-1 (M + gamma D + gamma^2 K) up to the controller's terms: a
// block-diagonal scaling of a positive definite matrix, whose leading blocks stay regular.
// Storage is one contiguous array, block row after block row, each block column-major: the
// factorisation and the solves stream through memory once (a chain of 1000 joints keeps its
// factors in ~1.2 MB, against ~5 MB for SUNDIALS' band storage of the same system).
#pragma once
#include <Eigen/Core>
#include <vector>

namespace flexdyn {
namespace detail {

class BlockBandMatrix {
 public:
  BlockBandMatrix() = default;
  BlockBandMatrix(int blocks, int block_size, int kl, int ku);

  int blocks() const { return nb_; }
  int block_size() const { return b_; }
  int lower() const { return kl_; }
  int upper() const { return ku_; }
  int size() const { return nb_ * b_; }
  /// Is block (I, J) inside the band (and the matrix)?
  bool in_band(int I, int J) const { return I >= 0 && J >= 0 && I < nb_ && J < nb_ && J - I <= ku_ && I - J <= kl_; }
  /// Column-major B x B storage of block (I, J), which must be in the band.
  double* block(int I, int J) { return data_.data() + offset(I, J); }
  const double* block(int I, int J) const { return data_.data() + offset(I, J); }
  /// Entry (i, j) (scalar indices) of a block in the band.
  double& at(int i, int j) { return block(i / b_, j / b_)[(j % b_) * b_ + i % b_]; }
  std::vector<double>& data() { return data_; }
  const std::vector<double>& data() const { return data_; }
  void set_zero();
  /// y = this * x (x, y of size(); y must not alias x).
  void multiply(const double* x, double* y) const;

 private:
  std::size_t offset(int I, int J) const {
    return (static_cast<std::size_t>(I) * static_cast<std::size_t>(kl_ + ku_ + 1) + static_cast<std::size_t>(J - I + kl_)) *
           static_cast<std::size_t>(b_ * b_);
  }
  int nb_ = 0, b_ = 0, kl_ = 0, ku_ = 0;
  std::vector<double> data_;
};

/// In-place block LU of `a`: afterwards the blocks below the diagonal hold L (its diagonal blocks
/// are identities, not stored), the diagonal blocks the inverses of U's diagonal blocks, the blocks
/// above U. False when a diagonal block is singular to working precision or not finite (the caller
/// reports a recoverable failure: CVODE then retries with a smaller step).
bool block_band_factor(BlockBandMatrix& a);
/// x = A^-1 x in place, with the factors block_band_factor left in `lu`.
void block_band_solve(const BlockBandMatrix& lu, double* x);

}  // namespace detail
}  // namespace flexdyn
