// Python bindings of the state estimators (estimation/): the continuous-discrete extended Kalman
// filter on drivetrains, rigid robots and the small-deformation model.
#include "convert.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

void expose_estimation(py::module_& m) {
  using EKF = ExtendedKalmanFilter;
  py::class_<EKF>(m, "ExtendedKalmanFilter",
      "Continuous-discrete extended Kalman filter: x' = f(x, u) + w (intensity Q) between measurements "
      "y = H x + v (covariance R); the Jacobians by autodiff, mean and covariance by RK4 substeps, the Joseph-form "
      "update. Made by ExtendedKalmanFilter.drivetrain / .rigid / .small_deformation / .compliant (docs/estimation.md).")
      .def_static("drivetrain",
                  [](const DrivetrainModel& d, const Array& H, const Array& Q, const Array& R, const Array& x0,
                     const Array& P0, double friction_epsilon) {
                    const char* fn = "ExtendedKalmanFilter.drivetrain";
                    return EKF::drivetrain(d, as_matrix(H.obj, "H", fn), as_matrix(Q.obj, "Q", fn),
                                           as_matrix(R.obj, "R", fn), as_vector(x0.obj, "x0", fn),
                                           as_matrix(P0.obj, "P0", fn), friction_epsilon);
                  },
                  py::arg("model"), py::arg("H"), py::arg("Q"), py::arg("R"), py::arg("x0"), py::arg("P0"),
                  py::arg("friction_epsilon") = 0.0,
                  "on a DrivetrainModel: the state without its energy accounts (size nx - 5), u its inputs; static "
                  "friction regularised (friction_epsilon > 0) or on its sliding law with sgn(w)")
      .def_static("rigid",
                  [](const Model& mo, const Array& H, const Array& Q, const Array& R, const Array& x0, const Array& P0) {
                    const char* fn = "ExtendedKalmanFilter.rigid";
                    return EKF::rigid(mo, as_matrix(H.obj, "H", fn), as_matrix(Q.obj, "Q", fn), as_matrix(R.obj, "R", fn),
                                      as_vector(x0.obj, "x0", fn), as_matrix(P0.obj, "P0", fn));
                  },
                  py::arg("model"), py::arg("H"), py::arg("Q"), py::arg("R"), py::arg("x0"), py::arg("P0"),
                  "on a rigid Model: y = (q, v), u = tau (revolute and prismatic joints)")
      .def_static("small_deformation",
                  [](const SmallDeformationModel& sm, const Array& H, const Array& Q, const Array& R, const Array& x0,
                     const Array& P0) {
                    const char* fn = "ExtendedKalmanFilter.small_deformation";
                    return EKF::small_deformation(sm, as_matrix(H.obj, "H", fn), as_matrix(Q.obj, "Q", fn),
                                                  as_matrix(R.obj, "R", fn), as_vector(x0.obj, "x0", fn),
                                                  as_matrix(P0.obj, "P0", fn));
                  },
                  py::arg("model"), py::arg("H"), py::arg("Q"), py::arg("R"), py::arg("x0"), py::arg("P0"),
                  "on a SmallDeformationModel: y = (x, xd)")
      .def_static("compliant",
                  [](const CompliantModel& cm, const Array& H, const Array& Q, const Array& R, const Array& x0,
                     const Array& P0) {
                    const char* fn = "ExtendedKalmanFilter.compliant";
                    return EKF::compliant(cm, as_matrix(H.obj, "H", fn), as_matrix(Q.obj, "Q", fn),
                                          as_matrix(R.obj, "R", fn), as_vector(x0.obj, "x0", fn),
                                          as_matrix(P0.obj, "P0", fn));
                  },
                  py::arg("model"), py::arg("H"), py::arg("Q"), py::arg("R"), py::arg("x0"), py::arg("P0"),
                  "on the exact CompliantModel in its embedding coordinates: y = (q, v), size nq + nv (unit "
                  "quaternions, normalised after every substep and update)")
      .def("predict", [](EKF& f, double dt, const Array& u, int substeps) {
             f.predict(dt, as_vector(u.obj, "u", "ExtendedKalmanFilter.predict"), substeps);
           },
           py::arg("dt"), py::arg("u"), py::arg("substeps") = 0,
           "mean and covariance over dt with u held (substeps 0: from the Jacobian's spectral radius)")
      .def("update", [](EKF& f, const Array& y) { f.update(as_vector(y.obj, "y", "ExtendedKalmanFilter.update")); },
           py::arg("y"), "apply the measurement y")
      .def("step", [](EKF& f, double dt, const Array& u, const Array& y, int substeps) {
             f.step(dt, as_vector(u.obj, "u", "ExtendedKalmanFilter.step"),
                    as_vector(y.obj, "y", "ExtendedKalmanFilter.step"), substeps);
           },
           py::arg("dt"), py::arg("u"), py::arg("y"), py::arg("substeps") = 0, "predict, then update")
      .def("set_state", [](EKF& f, const Array& x, const Array& P) {
             const char* fn = "ExtendedKalmanFilter.set_state";
             f.set_state(as_vector(x.obj, "x", fn), as_matrix(P.obj, "P", fn));
           },
           py::arg("x"), py::arg("P"))
      .def("rates", [](const EKF& f, const Array& x, const Array& u) {
             Eigen::VectorXd r;
             Eigen::MatrixXd F;
             f.rates(sized_vector(x.obj, "x", f.nx(), "ExtendedKalmanFilter.rates"),
                     sized_vector(u.obj, "u", f.nu(), "ExtendedKalmanFilter.rates"), r, F);
             return py::make_tuple(to_array(r), to_array(F));
           },
           py::arg("x"), py::arg("u"), "(f(x, u), df/dx)")
      .def_property_readonly("state", [](const EKF& f) { return to_array(f.state()); })
      .def_property_readonly("covariance", [](const EKF& f) { return to_array(f.covariance()); })
      .def_property_readonly("innovation", [](const EKF& f) { return to_array(f.innovation()); },
                             "y - H x before the last update")
      .def_property_readonly("innovation_covariance", [](const EKF& f) { return to_array(f.innovation_covariance()); })
      .def_property_readonly("gain", [](const EKF& f) { return to_array(f.gain()); })
      .def_property_readonly("time", &EKF::time, "the sum of the predicted intervals (s)")
      .def_property_readonly("nx", &EKF::nx)
      .def_property_readonly("nu", &EKF::nu)
      .def_property_readonly("ny", &EKF::ny);
}

}  // namespace flexdyn_py
