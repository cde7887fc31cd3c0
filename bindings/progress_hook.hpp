// simulate(..., progress=...) in Python: a display of the simulated time against the end time
// (flexdyn._progress.simulation_progress: tqdm when installed, in a terminal or a notebook, else a
// text bar; silent when stderr is not interactive unless progress=True is forced by "always").
// The integrator calls SimulationOptions::on_output at every output; the hook passes the time to
// Python at most every 0.1 s of wall time (and at the end), with the GIL taken for that call only,
// and ends the simulation with KeyboardInterrupt when Ctrl-C was pressed.
#pragma once
#include <chrono>
#include <memory>

#include "convert.hpp"

namespace flexdyn_py {

class ProgressHook {
 public:
  /// Thrown by the output hook on Ctrl-C; run_with_progress turns it into KeyboardInterrupt.
  struct Interrupted : std::exception {
    const char* what() const noexcept override { return "simulate: interrupted (KeyboardInterrupt)"; }
  };

  /// Reads `progress` from the keyword options (options_from skips it); with a display, installs
  /// the hook in o.
  ProgressHook(const py::kwargs& kw, const Eigen::VectorXd& t, flexdyn::SimulationOptions& o) {
    if (!kw.contains("progress")) return;
    const py::object p = kw["progress"];
    if (p.is_none() || t.size() < 2) return;
    bar_ = py::module_::import("flexdyn._progress").attr("simulation_progress")(p, t[0], t[t.size() - 1]);
    if (bar_.is_none()) return;
    auto state = std::make_shared<State>();
    state->t_end = t[t.size() - 1];
    PyObject* bar = bar_.ptr();  // alive as long as this hook: no reference counting without the GIL
    o.on_output = [bar, state](double time) {
      const auto now = std::chrono::steady_clock::now();
      if (now < state->next && time < state->t_end) return;
      state->next = now + std::chrono::milliseconds(100);
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Clear();
        throw Interrupted();
      }
      PyObject* r = PyObject_CallMethod(bar, "update", "d", time);
      if (r) {
        Py_DECREF(r);
        return;
      }
      const bool interrupted = PyErr_ExceptionMatches(PyExc_KeyboardInterrupt) != 0;  // Ctrl-C during the call
      PyErr_Clear();  // any other failure of the display does not stop the simulation
      if (interrupted) throw Interrupted();
    };
  }
  ~ProgressHook() {
    if (bar_.is_none()) return;
    PyObject* r = PyObject_CallMethod(bar_.ptr(), "close", nullptr);
    if (r) Py_DECREF(r);
    else PyErr_Clear();
  }
  ProgressHook(const ProgressHook&) = delete;
  ProgressHook& operator=(const ProgressHook&) = delete;

 private:
  struct State {
    std::chrono::steady_clock::time_point next{};
    double t_end = 0;
  };
  py::object bar_ = py::none();
};

}  // namespace flexdyn_py
