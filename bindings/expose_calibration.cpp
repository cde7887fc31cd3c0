// Python bindings of kinematic calibration (calibration/): DH robots, the identification Jacobian
// and the Levenberg-Marquardt calibrator, at the top level of the core like every folder (one
// _core.pyi), and gathered as flexdyn.calibration by python/flexdyn/calibration.py.
#include <pybind11/stl.h>

#include "flexdyn/calibration/calibrate.hpp"
#include "convert.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

namespace {

DhConvention convention_from(const std::string& s) {
  if (s == "standard") return DhConvention::Standard;
  if (s == "modified") return DhConvention::Modified;
  throw ArgumentError("DHRobot: convention must be 'standard' or 'modified', not '" + s + "'");
}

/// rows: a sequence of (theta_offset, d, a, alpha[, beta]) in rad and m (a 2-D array, or rows of
/// either length).
std::vector<DhRow> rows_from(const py::handle& rows) {
  const bool scalar_array = py::isinstance<py::array>(rows) && py::array::ensure(rows).ndim() == 0;
  if (scalar_array || (!py::isinstance<py::sequence>(rows) && !py::isinstance<py::array>(rows)))
    throw ArgumentError("DHRobot: rows must be a sequence of (theta_offset, d, a, alpha[, beta]) rows, one per joint");
  std::vector<DhRow> out;
  std::size_t i = 0;
  for (const py::handle row : rows) {
    ++i;
    const VectorXd r = as_vector(row, ("rows[" + std::to_string(i - 1) + "]").c_str(), "DHRobot");
    if (r.size() != 4 && r.size() != 5)
      throw ArgumentError("DHRobot: row " + std::to_string(i - 1) + " is (theta_offset, d, a, alpha[, beta]): 4 or 5 "
                          "numbers, got " + std::to_string(r.size()));
    out.push_back({r[0], r[1], r[2], r[3], r.size() == 5 ? r[4] : 0.0});
  }
  return out;
}

SE3 frame_arg(const OptionalArray& T, const char* name) {
  if (T.is_none()) return SE3::Identity();
  return se3_from_matrix(matrix4(T.obj, name, "DHRobot"), (std::string("DHRobot: ") + name).c_str());
}

RobustLoss loss_from(const std::string& s) {
  if (s == "squared") return RobustLoss::Squared;
  if (s == "huber") return RobustLoss::Huber;
  if (s == "cauchy") return RobustLoss::Cauchy;
  throw ArgumentError("calibrate: loss must be 'squared', 'huber' or 'cauchy', not '" + s + "'");
}

}  // namespace

void expose_calibration(py::module_& m) {
  py::module_& c = m;
  py::class_<DhRobot>(c, "DHRobot",
      "A serial robot from Denavit-Hartenberg rows (theta_offset, d, a, alpha[, beta]) in rad and m: standard "
      "(T = Rz(theta) Tz(d) Tx(a) Rx(alpha) Ry(beta)) or modified (T = Rx(alpha) Tx(a) Ry(beta) Rz(theta) Tz(d)), "
      "with base and tool 4x4 transforms.")
      .def(py::init([](const Array& rows, const std::string& convention, const OptionalArray& base,
                       const OptionalArray& tool) {
             return DhRobot(rows_from(rows.obj), convention_from(convention), frame_arg(base, "base"), frame_arg(tool, "tool"));
           }),
           py::arg("rows"), py::arg("convention") = "standard", py::arg("base") = py::none(), py::arg("tool") = py::none())
      .def_property_readonly("n", &DhRobot::n, "number of joints")
      .def_property_readonly("convention", [](const DhRobot& r) {
        return std::string(r.convention == DhConvention::Standard ? "standard" : "modified");
      })
      .def_property_readonly("rows", [](const DhRobot& r) {
        MatrixXd M(r.n(), 5);
        for (int i = 0; i < r.n(); ++i) {
          const DhRow& w = r.rows[static_cast<std::size_t>(i)];
          M.row(i) << w.theta_offset, w.d, w.a, w.alpha, w.beta;
        }
        return to_array(M);
      }, "n x 5: (theta_offset, d, a, alpha, beta) per joint")
      .def_property_readonly("base", [](const DhRobot& r) { return to_array(r.base.homogeneous()); })
      .def_property_readonly("tool", [](const DhRobot& r) { return to_array(r.tool.homogeneous()); })
      .def_property_readonly("parameters", [](const DhRobot& r) { return to_array(r.parameters()); },
                             "the flat parameter vector: 5 per row, then base and tool (x, y, z, rotation vector)")
      .def_property_readonly("parameter_names", &DhRobot::parameter_names)
      .def("with_parameters", [](const DhRobot& r, const Array& p) {
             return r.with_parameters(sized_vector(p.obj, "p", r.nparams(), "DHRobot.with_parameters"));
           }, py::arg("p"), "a copy with the flat parameter vector p")
      .def("pose", [](const DhRobot& r, const Array& q) {
             return to_array(r.pose(sized_vector(q.obj, "q", r.n(), "DHRobot.pose")).homogeneous());
           }, py::arg("q"), "the tool pose at joint angles q (4x4)")
      .def("to_model", [](const DhRobot& r) { return r.to_model(); },
           "the robot as an engine Model (massless links: kinematics; frame 'tool')")
      .def("__repr__", [](const DhRobot& r) {
        return "<flexdyn.calibration.DHRobot " + std::to_string(r.n()) + " joints, " +
               (r.convention == DhConvention::Standard ? "standard" : "modified") + " DH>";
      });
  c.def("identification_jacobian",
        [](const DhRobot& r, const Array& q, bool orientation) {
          return to_array(identification_jacobian(r, sized_vector(q.obj, "q", r.n(), "identification_jacobian"), orientation));
        },
        py::arg("robot"), py::arg("q"), py::arg("orientation") = false,
        "d pose / d parameters at q: 3 x nparams (positions) or 6 x nparams (with the tool's rotation), exact");
  py::class_<CalibrationResult>(c, "CalibrationResult", "What calibrate found.")
      .def_readonly("robot", &CalibrationResult::robot, "the identified DHRobot")
      .def_readonly("parameter_names", &CalibrationResult::parameter_names, "the parameters asked for")
      .def_property_readonly("iterations", [](const CalibrationResult& r) {
        py::list out;
        for (const CalibrationIteration& it : r.iterations)
          out.append(py::dict(py::arg("iteration") = it.iteration, py::arg("cost") = it.cost,
                              py::arg("rms_position") = it.rms_position, py::arg("max_position") = it.max_position,
                              py::arg("lambda") = it.lambda, py::arg("parameters") = to_array(it.parameters)));
        return out;
      }, "per iteration (0: the nominal robot): cost, rms and max position residual (m), damping, parameters")
      .def_property_readonly("residuals", [](const CalibrationResult& r) { return to_array(r.residuals); },
                             "K x 3 (m), or K x 6 with the orientation residuals (rad)")
      .def_property_readonly("covariance", [](const CalibrationResult& r) { return to_array(r.covariance); },
                             "of the parameters asked for (parameter_names order)")
      .def_property_readonly("identifiability", [](const CalibrationResult& r) {
        const Identifiability& id = r.identifiability;
        return py::dict(py::arg("singular_values") = to_array(id.singular_values), py::arg("rank") = id.rank,
                        py::arg("unidentifiable") = id.unidentifiable,
                        py::arg("null_combinations") = to_array(id.null_combinations),
                        py::arg("correlation") = to_array(id.correlation), py::arg("O1") = id.O1, py::arg("O2") = id.O2,
                        py::arg("O3") = id.O3, py::arg("O4") = id.O4);
      })
      .def_readonly("converged", &CalibrationResult::converged)
      .def_readonly("message", &CalibrationResult::message);
  c.def("select_poses",
        [](const DhRobot& nominal, const Array& candidates, int K, const std::optional<std::vector<std::string>>& parameters) {
          return select_poses(nominal, as_matrix(candidates.obj, "candidates", "select_poses"), K, parameters);
        },
        py::arg("nominal"), py::arg("candidates"), py::arg("K"), py::arg("parameters") = py::none(),
        "indices of K of the candidate joint samples (N x n), chosen greedily to maximise the observability "
        "index O1 of the scaled position Jacobian of the parameters named");
  c.def("calibrate",
        [](const DhRobot& nominal, const Array& q_samples, const Array& measurements,
           const std::optional<std::vector<std::string>>& parameters, const std::string& loss, double loss_scale,
           double orientation_weight, int max_iterations, double tolerance, double rank_tolerance) {
          const char* fn = "calibrate";
          CalibrationOptions o;
          o.parameters = parameters;
          o.loss = loss_from(loss);
          o.loss_scale = loss_scale;
          o.orientation_weight = orientation_weight;
          o.max_iterations = max_iterations;
          o.tolerance = tolerance;
          o.rank_tolerance = rank_tolerance;
          const MatrixXd Q = as_matrix(q_samples.obj, "q_samples", fn);
          const py::array y = float64_array(measurements.obj, "measurements", fn,
                                            py::array(measurements.obj).ndim() == 3 ? 3 : 2);
          if (y.ndim() == 3) {  // K x 4 x 4 poses
            if (y.shape(1) != 4 || y.shape(2) != 4)
              throw ArgumentError("calibrate: pose measurements must be K x 4 x 4");
            std::vector<SE3> poses;
            const double* d = static_cast<const double*>(y.data());
            for (py::ssize_t k = 0; k < y.shape(0); ++k) {
              const Eigen::Matrix4d T = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(d + 16 * k);
              if (!T.allFinite()) throw ArgumentError("calibrate: measurement " + std::to_string(k) + " is not finite");
              poses.push_back(se3_from_matrix(T, ("calibrate: measurement " + std::to_string(k)).c_str()));
            }
            return calibrate(nominal, Q, poses, o);
          }
          return calibrate(nominal, Q, as_matrix(measurements.obj, "measurements", fn), o);
        },
        py::arg("nominal"), py::arg("q_samples"), py::arg("measurements"), py::arg("parameters") = py::none(),
        py::arg("loss") = "squared", py::arg("loss_scale") = 1e-3, py::arg("orientation_weight") = 0.1,
        py::arg("max_iterations") = 100, py::arg("tolerance") = 1e-12, py::arg("rank_tolerance") = 1e-8,
        "Levenberg-Marquardt identification of the parameters named (default: theta_offset, d, a, alpha of every "
        "row and the tool position) from joint samples (K x n) and measured tool positions (K x 3) or poses "
        "(K x 4 x 4); unidentifiable combinations are named and left at nominal.");
}

}  // namespace flexdyn_py
