// Batched evaluation: one algorithm over the rows of 2-D arrays in one call, without the GIL, on
// one thread or spread over several (threads=; each thread its own copy of the Data, the model
// shared read-only). Row k of the result depends on row k of the inputs only, so every thread
// count gives identical results.
#pragma once
#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

#include "convert.hpp"

namespace flexdyn_py {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Checks `threads` (0: one per core) and returns how many to use for N rows.
int thread_count(int threads, Eigen::Index rows, const char* fn);

/// out.row(k) = algo(data, k) for k < N: `algo(Data&, k)` returns the row (any Eigen vector).
/// Thread 0 uses `data`; the others use copies made from it.
template <typename DataT, typename Algo>
RowMatrix run_rows(DataT& data, Eigen::Index N, Eigen::Index cols, int threads, Algo algo) {
  RowMatrix out(N, cols);
  py::gil_scoped_release release;
  if (threads <= 1) {
    for (Eigen::Index k = 0; k < N; ++k) out.row(k) = algo(data, k).transpose();
    return out;
  }
  std::vector<DataT> copies(static_cast<std::size_t>(threads - 1), data);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  std::vector<std::thread> pool;
  const Eigen::Index chunk = (N + threads - 1) / threads;
  for (int t = 0; t < threads; ++t) {
    DataT& d = t == 0 ? data : copies[static_cast<std::size_t>(t - 1)];
    const Eigen::Index begin = t * chunk, end = std::min(N, begin + chunk);
    pool.emplace_back([&, begin, end, t]() {
      try {
        for (Eigen::Index k = begin; k < end; ++k) out.row(k) = algo(d, k).transpose();
      } catch (...) {
        errors[static_cast<std::size_t>(t)] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return out;
}

/// The batched arguments: three (N, n_k) arrays with the same N.
struct Rows3 {
  MatrixArg a, b, c;
  Rows3(const Array& A, const char* na, Eigen::Index ca, const Array& B, const char* nb, Eigen::Index cb,
        const Array& C, const char* nc, Eigen::Index cc, const char* fn)
      : a(A, na, fn), b(B, nb, fn), c(C, nc, fn) {
    a.shaped(-1, ca);
    b.shaped(a.rows(), cb);
    c.shaped(a.rows(), cc);
    if (!a.map().allFinite() || !b.map().allFinite() || !c.map().allFinite())
      throw ArgumentError(std::string(fn) + ": the inputs have non-finite entries");
  }
  Eigen::Index rows() const { return a.rows(); }
  static Eigen::Map<const VectorXd> row(const MatrixArg& x, Eigen::Index k) {
    return Eigen::Map<const VectorXd>(x.row(k), x.cols());
  }
};

}  // namespace flexdyn_py
