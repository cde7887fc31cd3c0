// Python bindings of the loaders (io/): URDF files and strings, with flexdyn's compliance and
// closed-chain extensions.
#include "convert.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

namespace {

UrdfOptions urdf_options(bool strict, const py::object& repair) {
  UrdfOptions o;
  o.strict = strict;
  if (!repair.is_none()) {
    if (!py::isinstance<py::str>(repair))
      throw ArgumentError("load_urdf: repair must be None or a string ('clamp'), got " + py::repr(repair).cast<std::string>());
    o.repair = inertia_repair_from_name(repair.cast<std::string>());
  }
  return o;
}

/// Each of model.warnings as a Python UserWarning (an exception under a warnings-as-errors filter).
Model warned(Model mo) {
  for (const auto& w : mo.warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) < 0) throw py::error_already_set();
  return mo;
}

}  // namespace

void expose_io(py::module_& m) {
  m.def("load_urdf",
        [](const py::object& path, bool fb, bool strict, const py::object& repair) {
          return warned(load_urdf(path_string(path), fb, urdf_options(strict, repair)));
        },
        py::arg("path"), py::arg("floating_base") = false, py::arg("strict") = false, py::arg("repair") = py::none(),
        "Loads a URDF file into a Model (joint order and layout as Pinocchio's parser; floating_base: a free-flyer "
        "root joint named 'root_joint'). Physically inconsistent inertias are accepted with a warning (model.warnings, "
        "and a UserWarning each); strict=True refuses them (UrdfError); repair='clamp' makes them consistent "
        "(InertiaRepair::Clamp in io/urdf.hpp).");
  m.def("load_urdf_string",
        [](const std::string& xml, bool fb, const std::string& source, bool strict, const py::object& repair) {
          return warned(load_urdf_string(xml, fb, source, urdf_options(strict, repair)));
        },
        py::arg("xml"), py::arg("floating_base") = false, py::arg("source_name") = "<string>",
        py::arg("strict") = false, py::arg("repair") = py::none(),
        "Loads a URDF from its XML text (source_name names it in errors and warnings); options as load_urdf.");
  m.def("load_compliant_urdf", [](const py::object& path, bool fb) { return load_compliant_urdf(path_string(path), fb); },
        py::arg("path"), py::arg("floating_base") = false,
        "Loads a URDF whose joints may carry <flexdyn:compliance> elements into a CompliantModel (docs/io.md).");
  m.def("load_compliant_urdf_string", &load_compliant_urdf_string, py::arg("xml"), py::arg("floating_base") = false,
        py::arg("source_name") = "<string>", "load_compliant_urdf from URDF text.");
  m.def("load_closed_link_urdf", [](const py::object& path) { return load_closed_link_urdf(path_string(path)); },
        py::arg("path"),
        "Loads a closed-chain URDF into a ClosedLinkModel: the tree joints with <flexdyn:compliance>, plus "
        "<flexdyn:loop_joint> and <flexdyn:frame> elements (docs/io.md).");
  m.def("load_closed_link_urdf_string", &load_closed_link_urdf_string, py::arg("xml"),
        py::arg("source_name") = "<string>", "load_closed_link_urdf from URDF text.");
}

}  // namespace flexdyn_py
