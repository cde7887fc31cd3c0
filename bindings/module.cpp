// Python bindings: flexdyn._core. The pure-Python package python/flexdyn re-exports these names.
// Arrays in (read in place when they can be, convert.hpp), numpy arrays out; C++ exceptions become
// Python exceptions (flexdyn.Error and subclasses; ArgumentError is a ValueError). Each folder of
// the house is bound in its own expose_<folder>.cpp.
#include <cstring>

#include "convert.hpp"
#include "expose.hpp"

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  using namespace flexdyn;
  m.doc() = "flexdyn: dynamics of robots with compliant joints (C++ core)";
  m.attr("__version__") = FLEXDYN_VERSION;

  static py::exception<Error> exc_error(m, "Error", PyExc_RuntimeError);
  static py::exception<ModelError> exc_model(m, "ModelError", exc_error.ptr());
  static py::exception<UrdfError> exc_urdf(m, "UrdfError", exc_model.ptr());
  // ArgumentError is a flexdyn.Error and a ValueError (bad values), as in C++ it is an Error
  static py::object exc_arg = [&] {
    py::tuple bases = py::make_tuple(exc_error, py::handle(PyExc_ValueError));
    py::object e = py::reinterpret_steal<py::object>(PyErr_NewException((m.attr("__name__").cast<std::string>() + ".ArgumentError").c_str(), bases.ptr(), nullptr));
    m.attr("ArgumentError") = e;
    return e;
  }();
  static py::exception<ConvergenceError> exc_conv(m, "ConvergenceError", exc_error.ptr());
  static py::exception<SimulationError> exc_sim(m, "SimulationError", exc_error.ptr());
  static py::exception<LoopClosureError> exc_loop(m, "LoopClosureError", exc_error.ptr());
  exc_error.doc() = "Base class of every error flexdyn raises (a RuntimeError).";
  exc_model.doc() = "An inconsistent model: bad inertia, joint, parameter or name.";
  exc_urdf.doc() = "A URDF that cannot be read or describes an invalid robot (the message names file, line, link, joint).";
  exc_arg.attr("__doc__") = "A bad argument: wrong size, non-finite entries, unknown name, bad option (a flexdyn.Error and a ValueError).";
  exc_conv.doc() = "An iteration that did not converge (static deflection, quadrature).";
  exc_sim.doc() = "An integration that failed; the message names the time and the cause.";
  exc_loop.doc() = "A loop that cannot close, or a singular loop configuration.";
  // what() is bytes, not necessarily UTF-8 (a URDF's names are copied into messages as they are):
  // decoded with backslashreplace, so a byte such as 0xff reads "\xff" and the error keeps its type
  static auto raise = [](const py::handle& type, const char* what) {
    py::object text = py::reinterpret_steal<py::object>(
        PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)), "backslashreplace"));
    if (!text) return;  // only a failed allocation: its MemoryError is the error set
    PyErr_SetObject(type.ptr(), text.ptr());
  };
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UrdfError& e) {
      raise(exc_urdf, e.what());
    } catch (const ModelError& e) {
      raise(exc_model, e.what());
    } catch (const ArgumentError& e) {
      raise(exc_arg, e.what());
    } catch (const ConvergenceError& e) {
      raise(exc_conv, e.what());
    } catch (const SimulationError& e) {
      raise(exc_sim, e.what());
    } catch (const LoopClosureError& e) {
      raise(exc_loop, e.what());
    } catch (const Error& e) {
      raise(exc_error, e.what());
    }
  });

  flexdyn_py::expose_model(m);
  flexdyn_py::expose_algorithm(m);
  flexdyn_py::expose_compliant(m);
  flexdyn_py::expose_small_deformation(m);
  flexdyn_py::expose_drivetrain(m);
  flexdyn_py::expose_closed_chain(m);
  flexdyn_py::expose_rigid_loop(m);
  flexdyn_py::expose_contact(m);
  flexdyn_py::expose_estimation(m);
  flexdyn_py::expose_simulation(m);
  flexdyn_py::expose_contact_control(m);
  flexdyn_py::expose_gait(m);
  flexdyn_py::expose_calibration(m);
  flexdyn_py::expose_analysis(m);
  flexdyn_py::expose_io(m);
}
