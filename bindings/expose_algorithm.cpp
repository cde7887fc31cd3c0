// Python bindings of the rigid algorithms (algorithm/): rnea, aba, crba, nonlinear effects,
// gravity, their derivatives, and the batched calls. The single calls are the hot path: their
// arrays are read in place (convert.hpp) and their checks (sizes, finiteness, unit quaternions)
// are C++ loops, with no Python-level work.
#include <chrono>

#include "batch.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

int thread_count(int threads, Eigen::Index rows, const char* fn) {
  if (threads < 0) throw ArgumentError(std::string(fn) + ": threads must be >= 0 (0: one per core), got " + std::to_string(threads));
  int n = threads == 0 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : threads;
  return static_cast<int>(std::max<Eigen::Index>(1, std::min<Eigen::Index>(n, rows)));
}

namespace {

AlignedVector<Vector6<double>> external_forces(const Model& model, const OptionalArray& fext, const char* fn) {
  const MatrixArg f(fext, "fext", fn);
  f.shaped(model.njoints, 6);
  AlignedVector<Vector6<double>> out(static_cast<std::size_t>(model.njoints));
  for (int i = 0; i < model.njoints; ++i) out[i] = Eigen::Map<const Vector6<double>>(f.row(i));
  return out;
}

}  // namespace

void expose_algorithm(py::module_& m) {
  m.def("rnea",
      [](const Model& mo, Data& d, const Array& q, const Array& v, const Array& a, const OptionalArray& fext) {
        const char* fn = "rnea";
        check_data(mo, d, fn);
        const VectorArg qa = configuration(mo, q.obj, fn), va(v, "v", fn), aa(a, "a", fn);
        if (fext.is_none()) return to_array(rnea(mo, d, qa.map(), va.map(), aa.map()));
        return to_array(rnea(mo, d, qa.map(), va.map(), aa.map(), external_forces(mo, fext, fn)));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("a"), py::arg("fext") = py::none(),
      "Inverse dynamics tau = M(q) a + C(q, v) v + g(q) - J^T fext (recursive Newton-Euler; data.tau). fext: "
      "(njoints, 6) array of [force; moment] on each body in its joint frame.");
  m.def("aba",
      [](const Model& mo, Data& d, const Array& q, const Array& v, const Array& tau, const OptionalArray& fext) {
        const char* fn = "aba";
        check_data(mo, d, fn);
        const VectorArg qa = configuration(mo, q.obj, fn), va(v, "v", fn), ta(tau, "tau", fn);
        if (fext.is_none()) return to_array(aba(mo, d, qa.map(), va.map(), ta.map()));
        return to_array(aba(mo, d, qa.map(), va.map(), ta.map(), external_forces(mo, fext, fn)));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("fext") = py::none(),
      "Forward dynamics ddq = M^-1 (tau - C v - g + J^T fext) by the articulated-body algorithm (data.ddq).");
  m.def("crba",
      [](const Model& mo, Data& d, const Array& q) {
        check_data(mo, d, "crba");
        return to_array(crba(mo, d, configuration(mo, q.obj, "crba").map()));
      },
      py::arg("model"), py::arg("data"), py::arg("q"),
      "Joint-space mass matrix M(q) by the composite-rigid-body algorithm, both triangles (data.M).");
  m.def("nonlinear_effects",
      [](const Model& mo, Data& d, const Array& q, const Array& v) {
        const char* fn = "nonlinear_effects";
        check_data(mo, d, fn);
        return to_array(nonlinear_effects(mo, d, configuration(mo, q.obj, fn).map(), VectorArg(v, "v", fn).map()));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), "C(q, v) v + g(q) (data.nle).");
  m.def("generalized_gravity",
      [](const Model& mo, Data& d, const Array& q) {
        check_data(mo, d, "generalized_gravity");
        return to_array(generalized_gravity(mo, d, configuration(mo, q.obj, "generalized_gravity").map()));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), "g(q), the torques that hold the robot still (data.g).");
  m.def("rnea_derivatives",
      [](const Model& mo, const Array& q, const Array& v, const Array& a) {
        const char* fn = "rnea_derivatives";
        const VectorArg qa = configuration(mo, q.obj, fn), va(v, "v", fn), aa(a, "a", fn);
        AutodiffWorkspace ws(mo);
        const RneaDerivatives r = rnea_derivatives(ws, qa.map(), va.map(), aa.map());
        return py::make_tuple(to_array(r.dtau_dq), to_array(r.dtau_dv), to_array(r.dtau_da));
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("a"),
      "(dtau/dq, dtau/dv, dtau/da) by forward-mode automatic differentiation; dq is with respect to the "
      "coordinates of q (nv x nq).");
  m.def("aba_derivatives",
      [](const Model& mo, const Array& q, const Array& v, const Array& tau) {
        const char* fn = "aba_derivatives";
        const VectorArg qa = configuration(mo, q.obj, fn), va(v, "v", fn), ta(tau, "tau", fn);
        AutodiffWorkspace ws(mo);
        const AbaDerivatives r = aba_derivatives(ws, qa.map(), va.map(), ta.map());
        return py::make_tuple(to_array(r.dddq_dq), to_array(r.dddq_dv), to_array(r.dddq_dtau));
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"),
      "(dddq/dq, dddq/dv, dddq/dtau) by forward-mode automatic differentiation (nv x nq, nv x nv, nv x nv).");

  // ---- batched evaluation: many states in one call (rows of 2-D arrays) ---------------
  auto batch = [&m](const char* name, auto algo, const char* third, const char* doc) {
    m.def(name,
        [name, algo, third](const Model& mo, Data& d, const Array& Q, const Array& V, const Array& X, int threads) {
          check_data(mo, d, name);
          const Rows3 r(Q, "q", mo.nq, V, "v", mo.nv, X, third, mo.nv, name);
          return run_rows(d, r.rows(), mo.nv, thread_count(threads, r.rows(), name), [&](Data& dk, Eigen::Index k) {
            return algo(mo, dk, Rows3::row(r.a, k), Rows3::row(r.b, k), Rows3::row(r.c, k));
          });
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg(third), py::arg("threads") = 1, doc);
  };
  batch("rnea_batch",
        [](const Model& mo, Data& d, const VecRefD& q, const VecRefD& v, const VecRefD& a) -> const VectorXd& {
          return rnea(mo, d, q, v, a);
        },
        "a", "RNEA for every row of q (N x nq), v, a (N x nv); returns N x nv torques. threads: how many threads "
             "share the rows (0: one per core); the results do not depend on it. Quaternion norms are not checked.");
  batch("aba_batch",
        [](const Model& mo, Data& d, const VecRefD& q, const VecRefD& v, const VecRefD& tau) -> const VectorXd& {
          return aba(mo, d, q, v, tau);
        },
        "tau", "ABA for every row of q (N x nq), v, tau (N x nv); returns N x nv accelerations. threads: as rnea_batch.");

  // the bare C++ cost of the batched rows, for bench/python_overhead.py (no Python, no copies)
  m.def("_time_rows",
      [](const std::string& algo, const Model& mo, Data& d, const Array& Q, const Array& V, const Array& X, int repeats) {
        const Rows3 r(Q, "q", mo.nq, V, "v", mo.nv, X, "x", mo.nv, "_time_rows");
        double best = 1e300, sink = 0;
        py::gil_scoped_release release;
        for (int rep = 0; rep < repeats; ++rep) {
          const auto t0 = std::chrono::steady_clock::now();
          for (Eigen::Index k = 0; k < r.rows(); ++k) {
            const auto q = Rows3::row(r.a, k), v = Rows3::row(r.b, k), x = Rows3::row(r.c, k);
            if (algo == "rnea") sink += rnea(mo, d, q, v, x)[0];
            else if (algo == "aba") sink += aba(mo, d, q, v, x)[0];
            else sink += crba(mo, d, q)(0, 0);
          }
          best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        if (!std::isfinite(sink)) best = -1;
        return best / static_cast<double>(r.rows());
      },
      py::arg("algorithm"), py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("x"),
      py::arg("repeats") = 5,
      "Seconds per row of the bare C++ call (rnea, aba or crba) over the rows, fastest of `repeats` passes "
      "(a benchmark helper).");
}

}  // namespace flexdyn_py
