// Python bindings of the loaders (io/): URDF files and strings, with flexdyn's compliance and
// closed-chain extensions.
#include "convert.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

void expose_io(py::module_& m) {
  m.def("load_urdf", [](const py::object& path, bool fb) { return load_urdf(path_string(path), fb); },
        py::arg("path"), py::arg("floating_base") = false,
        "Loads a URDF file into a Model (joint order and layout as Pinocchio's parser; floating_base: a free-flyer "
        "root joint named 'root_joint').");
  m.def("load_urdf_string", &load_urdf_string, py::arg("xml"), py::arg("floating_base") = false,
        py::arg("source_name") = "<string>", "Loads URDF text; source_name names it in error messages.");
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
