// Python bindings of the seed's small-deformation formulation (small_deformation/): the model and
// its data, forward and inverse dynamics, static deflection and the state conversions.
#include "batch.hpp"
#include "archive_pickle.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

namespace {

void check_small_data(const SmallDeformationModel& s, const SmallDeformationData& d, const char* fn) {
  if (static_cast<int>(d.omega.size()) != s.n() + 1 || d.xdd.size() != s.nx())
    throw ArgumentError(std::string(fn) + ": data was not created for this model (model.create_data())");
}

}  // namespace

void expose_small_deformation(py::module_& m) {
  py::class_<SmallDeformationModel> smodel(m, "SmallDeformationModel",
      "The seed's small-deformation formulation of a CompliantModel whose joints are all compliant: "
      "first-order deformation kinematics, links as free bodies. State x and rate xd (its q and v): 7 numbers per "
      "joint, [q, d (3), delta (3)] in the joint's axis frame (the URDF joint frame turned so the axis is z).");
  py::class_<SmallDeformationData> sdata(m, "SmallDeformationData",
      "Scratch and results of the small-deformation dynamics for one SmallDeformationModel.");
  smodel.def(archive_pickle<SmallDeformationModel, &small_deformation_model_from_archive>());
  smodel.def(py::init<const CompliantModel&>(), py::arg("compliant_model"))
      .def_property_readonly("compliant", [](const SmallDeformationModel& s) -> const CompliantModel& { return s.compliant; },
                             py::return_value_policy::reference_internal,
                             "the exact model of the same robot (a view: it lives as long as this model)")
      .def_property_readonly("n", &SmallDeformationModel::n, "number of joints")
      .def_property_readonly("nx", &SmallDeformationModel::nx, "size of the state: 7 n")
      .def_property_readonly("nq", &SmallDeformationModel::nq, "size of q = x: 7 n")
      .def_property_readonly("nv", &SmallDeformationModel::nv, "size of v = xd: 7 n")
      .def_property_readonly("nu", &SmallDeformationModel::nu, "motor inputs: one per joint")
      .def("axis_frame", [](const SmallDeformationModel& s, int joint) -> Eigen::Matrix3d {
            if (joint < 1 || joint > s.n()) throw ArgumentError("axis_frame: joint index out of range");
            return s.joints[static_cast<std::size_t>(joint)].R_axis;
          }, py::arg("joint"), "Rotation of joint's axis frame in its URDF joint frame (joint: 1..n).")
      .def("create_data", [](const SmallDeformationModel& s) { return SmallDeformationData(s); },
           "A new SmallDeformationData.")
      .def("undeformed_state",
           [](const SmallDeformationModel& s, const Array& q) {
             return to_array(s.undeformed_state(VectorArg(q, "q_rigid", "undeformed_state").map()));
           },
           py::arg("q_rigid"), "The state with zero deformation at the rigid configuration q_rigid.")
      .def("undeformed_rate",
           [](const SmallDeformationModel& s, const Array& v) {
             return to_array(s.undeformed_rate(VectorArg(v, "v_rigid", "undeformed_rate").map()));
           },
           py::arg("v_rigid"), "The rate with zero deformation rate at the rigid velocity v_rigid.")
      .def("__repr__", [](const SmallDeformationModel& s) {
        return "<flexdyn.SmallDeformationModel '" + s.compliant.rigid.name + "' n=" + std::to_string(s.n()) +
               " nx=" + std::to_string(s.nx()) + ">";
      });
  sdata
      .def(py::init<const SmallDeformationModel&>(), py::arg("model"))
      .def_property_readonly("xdd", [](const SmallDeformationData& d) { return to_array(d.xdd); },
                             "the state's rate of rate of the last call")
      .def_property_readonly("u", [](const SmallDeformationData& d) { return to_array(d.u); },
                             "motor inputs of the last inverse dynamics");
  m.def("small_deformation_forward_dynamics",
        [](const SmallDeformationModel& s, SmallDeformationData& d, const Array& x, const Array& xd, const Array& u) {
          const char* fn = "small_deformation_forward_dynamics";
          check_small_data(s, d, fn);
          return to_array(small_deformation_forward_dynamics<double>(s, d, VectorArg(x, "x", fn).map(),
                                                                     VectorArg(xd, "xd", fn).map(), VectorArg(u, "u", fn).map()));
        },
        py::arg("model"), py::arg("data"), py::arg("x"), py::arg("xd"), py::arg("u"),
        "Rate of the state rate (seed ch. 8, Fig 8.2) for motor inputs u (gear: rotor torque; direct: axial torque).");
  m.def("small_deformation_inverse_dynamics",
        [](const SmallDeformationModel& s, SmallDeformationData& d, const Array& x, const Array& xd, const Array& qdd) {
          const char* fn = "small_deformation_inverse_dynamics";
          check_small_data(s, d, fn);
          const VectorXd u = small_deformation_inverse_dynamics<double>(
              s, d, VectorArg(x, "x", fn).map(), VectorArg(xd, "xd", fn).map(), VectorArg(qdd, "qdd", fn).map());
          return py::make_tuple(to_array(u), to_array(d.xdd));
        },
        py::arg("model"), py::arg("data"), py::arg("x"), py::arg("xd"), py::arg("qdd"),
        "Seed ch. 7: motor inputs u and the state's rate of rate (deformation accelerations) when the motor-side "
        "angles follow the prescribed accelerations qdd.");
  m.def("small_deformation_forward_dynamics_batch",
        [](const SmallDeformationModel& s, SmallDeformationData& d, const Array& X, const Array& XD, const Array& U,
           int threads) {
          const char* fn = "small_deformation_forward_dynamics_batch";
          check_small_data(s, d, fn);
          const Rows3 r(X, "x", s.nx(), XD, "xd", s.nx(), U, "u", s.n(), fn);
          return run_rows(d, r.rows(), s.nx(), thread_count(threads, r.rows(), fn), [&](SmallDeformationData& dk, Eigen::Index k) {
            return small_deformation_forward_dynamics<double>(s, dk, Rows3::row(r.a, k), Rows3::row(r.b, k), Rows3::row(r.c, k));
          });
        },
        py::arg("model"), py::arg("data"), py::arg("x"), py::arg("xd"), py::arg("u"), py::arg("threads") = 1,
        "Small-deformation forward dynamics for every row of x, xd (N x nx) and u (N x n). threads: as rnea_batch.");
  const StaticDeflectionOptions defaults;
  m.def("static_deflection",
        [](const SmallDeformationModel& s, const Array& q, const std::string& method, double tol, int max_iter,
           const py::object& frame, const OptionalArray& wrench) {
          if (!wrench.is_none())
            throw ArgumentError("static_deflection: the small-deformation model takes no external wrench (wrench "
                                "must be None; the exact CompliantModel takes one)");
          StaticDeflectionOptions o;
          o.method = static_deflection_method_from_string(method);
          o.tolerance = tol;
          o.max_iterations = max_iter;
          if (!frame.is_none()) o.frame = 0;  // refused with the reason by the C++ function
          return static_deflection(s, VectorArg(q, "q_rigid", "static_deflection").map(), o);
        },
        py::arg("model"), py::arg("q_rigid"), py::arg("method") = "newton", py::arg("tolerance") = defaults.tolerance,
        py::arg("max_iterations") = defaults.max_iterations, py::arg("frame") = py::none(), py::arg("wrench") = py::none(),
        "Static equilibrium of the small-deformation model under gravity with the motor-side angles held at "
        "q_rigid (the exact model's solver and options; no external wrench). Returns a StaticDeflectionResult "
        "(q: the state x).");
  m.def("small_to_exact_state",
        [](const SmallDeformationModel& s, const Array& x, const Array& xd) {
          VectorXd q, v;
          small_to_exact_state(s, VectorArg(x, "x", "small_to_exact_state").map(),
                               VectorArg(xd, "xd", "small_to_exact_state").map(), q, v);
          return py::make_tuple(to_array(q), to_array(v));
        },
        py::arg("model"), py::arg("x"), py::arg("xd"),
        "(q, v) of model.compliant with the same deformation (R_D = exp(delta)).");
  m.def("exact_to_small_state",
        [](const SmallDeformationModel& s, const Array& q, const Array& v) {
          VectorXd x, xd;
          exact_to_small_state(s, VectorArg(q, "q", "exact_to_small_state").map(),
                               VectorArg(v, "v", "exact_to_small_state").map(), x, xd);
          return py::make_tuple(to_array(x), to_array(xd));
        },
        py::arg("model"), py::arg("q"), py::arg("v"),
        "(x, xd) of the small-deformation model from the exact model's (q, v): delta = log R_D.");
}

}  // namespace flexdyn_py
