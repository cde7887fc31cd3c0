// Python bindings of kinematic calibration (calibration/): DH robots, the identification Jacobian
// and the Levenberg-Marquardt calibrator, at the top level of the core like every folder (one
// _core.pyi), and gathered as flexdyn.calibration by python/flexdyn/calibration.py.
#include <pybind11/stl.h>

#include "flexdyn/calibration/calibrate.hpp"
#include "convert.hpp"
#include "archive_pickle.hpp"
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

/// fixed_rows: 1-based row numbers (as in the parameter names) of rows without a joint.
void mark_fixed(std::vector<DhRow>& rows, const std::vector<int>& fixed) {
  for (int f : fixed) {
    if (f < 1 || f > static_cast<int>(rows.size()))
      throw ArgumentError("DHRobot: fixed_rows has " + std::to_string(f) + ", rows are numbered 1.." +
                          std::to_string(rows.size()) + " (as in the parameter names)");
    rows[static_cast<std::size_t>(f - 1)].fixed = true;
  }
}

/// masses (n), coms (n x 3), inertias (n x 3 x 3 about the CoM, or none: each body a 3 cm solid
/// sphere, 2/5 m r^2; a static deflection does not depend on it, the engine needs it positive).
std::vector<Inertia> inertias_from(const Array& masses, const Array& coms, const OptionalArray& inertias, const char* fn) {
  const VectorXd m = as_vector(masses.obj, "masses", fn);
  const MatrixXd c = as_matrix(coms.obj, "coms", fn);
  if (c.rows() != m.size() || c.cols() != 3)
    throw ArgumentError(std::string(fn) + ": masses has " + std::to_string(m.size()) + " entries, so coms must be " +
                        std::to_string(m.size()) + " x 3 (one per mass), got " + std::to_string(c.rows()) + " x " +
                        std::to_string(c.cols()));
  std::vector<Eigen::Matrix3d> I(static_cast<std::size_t>(m.size()));
  for (Eigen::Index k = 0; k < m.size(); ++k)
    I[static_cast<std::size_t>(k)] = 0.4 * m[k] * 0.03 * 0.03 * Eigen::Matrix3d::Identity();
  if (!inertias.is_none()) {
    const py::array a = float64_array(inertias.obj, "inertias", fn, 3);
    if (a.shape(0) != m.size() || a.shape(1) != 3 || a.shape(2) != 3)
      throw ArgumentError(std::string(fn) + ": inertias must be " + std::to_string(m.size()) + " x 3 x 3");
    const double* d = static_cast<const double*>(a.data());
    for (Eigen::Index k = 0; k < m.size(); ++k)
      I[static_cast<std::size_t>(k)] = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d + 9 * k);
  }
  std::vector<Inertia> out;
  for (Eigen::Index k = 0; k < m.size(); ++k) {
    if (!(m[k] >= 0) || !std::isfinite(m[k]))
      throw ArgumentError(std::string(fn) + ": masses[" + std::to_string(k) + "] must be finite and >= 0, got " +
                          std::to_string(m[k]));
    out.emplace_back(m[k], Eigen::Vector3d(c.row(k).transpose()), I[static_cast<std::size_t>(k)]);
  }
  return out;
}

SE3 frame_arg(const OptionalArray& T, const char* name) {
  if (T.is_none()) return SE3::Identity();
  return se3_from_matrix(matrix4(T.obj, name, "DHRobot"), (std::string("DHRobot: ") + name).c_str());
}

/// K x n joint samples of the robot (ArgumentError naming the function otherwise).
MatrixXd joint_samples(const Array& Q, const DhRobot& r, const char* fn) {
  const MatrixXd q = as_matrix(Q.obj, "q_samples", fn);
  if (q.cols() != r.njoints())
    throw ArgumentError(std::string(fn) + ": q_samples has " + std::to_string(q.cols()) + " columns, the robot " +
                        std::to_string(r.njoints()) + " joints");
  return q;
}

/// K poses as a K x 4 x 4 array.
template <typename PoseOf>
py::array_t<double> pose_stack(Eigen::Index K, PoseOf pose_of) {
  py::array_t<double> out({static_cast<py::ssize_t>(K), py::ssize_t(4), py::ssize_t(4)});
  double* d = out.mutable_data();
  for (Eigen::Index k = 0; k < K; ++k) {
    const Eigen::Matrix4d T = pose_of(k).homogeneous();
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(d + 16 * k) = T;
  }
  return out;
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
      .def(archive_pickle<DhRobot, &dh_robot_from_archive>())
      .def(py::init([](const Array& rows, const std::string& convention, const OptionalArray& base,
                       const OptionalArray& tool, const std::vector<int>& fixed_rows) {
             std::vector<DhRow> r = rows_from(rows.obj);
             mark_fixed(r, fixed_rows);
             return DhRobot(r, convention_from(convention), frame_arg(base, "base"), frame_arg(tool, "tool"));
           }),
           py::arg("rows"), py::arg("convention") = "standard", py::arg("base") = py::none(), py::arg("tool") = py::none(),
           py::arg("fixed_rows") = std::vector<int>{},
           "fixed_rows: row numbers (1-based, as in the parameter names) of rows without a joint")
      .def_property_readonly("n", &DhRobot::njoints, "number of joints (the size of q)")
      .def_property_readonly("nrows", &DhRobot::nrows, "number of rows (joints and fixed rows)")
      .def_property_readonly("fixed_rows", [](const DhRobot& r) {
        std::vector<int> out;
        for (int i = 0; i < r.nrows(); ++i)
          if (r.rows[static_cast<std::size_t>(i)].fixed) out.push_back(i + 1);
        return out;
      }, "the rows without a joint (1-based)")
      .def_property_readonly("convention", [](const DhRobot& r) {
        return std::string(r.convention == DhConvention::Standard ? "standard" : "modified");
      })
      .def_property_readonly("rows", [](const DhRobot& r) {
        MatrixXd M(r.nrows(), 5);
        for (int i = 0; i < r.nrows(); ++i) {
          const DhRow& w = r.rows[static_cast<std::size_t>(i)];
          M.row(i) << w.theta_offset, w.d, w.a, w.alpha, w.beta;
        }
        return to_array(M);
      }, "nrows x 5: (theta_offset, d, a, alpha, beta) per row")
      .def_property_readonly("base", [](const DhRobot& r) { return to_array(r.base.homogeneous()); })
      .def_property_readonly("tool", [](const DhRobot& r) { return to_array(r.tool.homogeneous()); })
      .def_property_readonly("parameters", [](const DhRobot& r) { return to_array(r.parameters()); },
                             "the flat parameter vector: 5 per row, then base and tool (x, y, z, rotation vector)")
      .def_property_readonly("parameter_names", &DhRobot::parameter_names)
      .def("with_parameters", [](const DhRobot& r, const Array& p) {
             return r.with_parameters(sized_vector(p.obj, "p", r.nparams(), "DHRobot.with_parameters"));
           }, py::arg("p"), "a copy with the flat parameter vector p")
      .def("pose", [](const DhRobot& r, const Array& q) {
             return to_array(r.pose(sized_vector(q.obj, "q", r.njoints(), "DHRobot.pose")).homogeneous());
           }, py::arg("q"), "the tool pose at joint angles q (4x4)")
      .def("poses", [](const DhRobot& r, const Array& Q) {
             const MatrixXd q = joint_samples(Q, r, "DHRobot.poses");
             return pose_stack(q.rows(), [&](Eigen::Index k) { return r.pose(q.row(k).transpose()); });
           }, py::arg("q_samples"), "the tool poses at the rows of q_samples (K x n): K x 4 x 4")
      .def("to_model", [](const DhRobot& r, const OptionalArray& masses, const OptionalArray& coms,
                          const OptionalArray& inertias) {
             if (masses.is_none()) return r.to_model();
             if (coms.is_none()) throw ArgumentError("DHRobot.to_model: masses need coms (one 3-vector per row)");
             const Eigen::Index nm = as_vector(masses.obj, "masses", "DHRobot.to_model").size();
             if (nm != r.nrows())
               throw ArgumentError("DHRobot.to_model: masses has " + std::to_string(nm) + " entries, the robot " +
                                   std::to_string(r.nrows()) + " rows (one body per row)");
             return r.to_model(inertias_from(Array{masses.obj}, Array{coms.obj}, inertias, "DHRobot.to_model"));
           }, py::arg("masses") = py::none(), py::arg("coms") = py::none(), py::arg("inertias") = py::none(),
           "the robot as an engine Model with frame 'tool': massless links (kinematics), or one body per row "
           "(masses, coms n x 3 and inertias n x 3 x 3 about the CoM, in the row's DH frame)")
      .def("__repr__", [](const DhRobot& r) {
        return "<flexdyn.calibration.DHRobot " + std::to_string(r.njoints()) + " joints, " +
               (r.convention == DhConvention::Standard ? "standard" : "modified") + " DH>";
      });
  py::class_<DhCompliance>(c, "DHCompliance",
      "Joint compliance of a DHRobot under gravity: one body per row (masses, coms n x 3 and optional inertias "
      "n x 3 x 3 about the CoM, in the row's DH frame), a payload at the tool, and per joint the stiffness about "
      "its axis and across it (N m/rad).")
      .def(archive_pickle<DhCompliance, &dh_compliance_from_archive>())
      .def(py::init([](const Array& masses, const Array& coms, const OptionalArray& inertias, const Array& axial,
                       const Array& tilt, double payload_mass, const OptionalArray& payload_com,
                       double translational_stiffness, const OptionalArray& gravity) {
             const char* fn = "DHCompliance";
             DhCompliance d;
             d.inertias = inertias_from(masses, coms, inertias, fn);
             d.axial_stiffness = as_vector(axial.obj, "axial_stiffness", fn);
             d.tilt_stiffness = as_vector(tilt.obj, "tilt_stiffness", fn);
             if (!(payload_mass >= 0) || !std::isfinite(payload_mass))
               throw ArgumentError("DHCompliance: payload_mass must be finite and >= 0, got " + std::to_string(payload_mass));
             d.payload = Inertia(payload_mass, payload_com.is_none() ? Eigen::Vector3d::Zero() : vector3(payload_com.obj, "payload_com", fn),
                                 Eigen::Matrix3d::Zero());
             d.translational_stiffness = translational_stiffness;
             if (!gravity.is_none()) d.gravity = vector3(gravity.obj, "gravity", fn);
             return d;
           }),
           py::arg("masses"), py::arg("coms"), py::arg("inertias") = py::none(), py::kw_only(),
           py::arg("axial_stiffness"), py::arg("tilt_stiffness"), py::arg("payload_mass") = 0.0,
           py::arg("payload_com") = py::none(), py::arg("translational_stiffness") = 1e9, py::arg("gravity") = py::none())
      .def_property_readonly("axial_stiffness", [](const DhCompliance& d) { return to_array(d.axial_stiffness); }, "N m/rad")
      .def_property_readonly("tilt_stiffness", [](const DhCompliance& d) { return to_array(d.tilt_stiffness); }, "N m/rad")
      .def_property_readonly("masses", [](const DhCompliance& d) {
        VectorXd m(static_cast<Eigen::Index>(d.inertias.size()));
        for (std::size_t k = 0; k < d.inertias.size(); ++k) m[static_cast<Eigen::Index>(k)] = d.inertias[k].mass;
        return to_array(m);
      })
      .def_property_readonly("payload_mass", [](const DhCompliance& d) { return d.payload.mass; })
      .def("with_stiffness", [](const DhCompliance& d, const Array& axial, const Array& tilt) {
             DhCompliance out = d;
             out.axial_stiffness = as_vector(axial.obj, "axial_stiffness", "DHCompliance.with_stiffness");
             out.tilt_stiffness = as_vector(tilt.obj, "tilt_stiffness", "DHCompliance.with_stiffness");
             return out;
           }, py::arg("axial_stiffness"), py::arg("tilt_stiffness"), "a copy with other stiffness values")
      .def("__repr__", [](const DhCompliance& d) {
        return "<flexdyn.calibration.DHCompliance " + std::to_string(d.axial_stiffness.size()) + " joints>";
      });
  c.def("to_compliant_model", &to_compliant_model, py::arg("robot"), py::arg("compliance"),
        "the engine's CompliantModel of the robot (gear-driven joints, K_r = diag(k_tilt, k_tilt, k_axis))");
  c.def("deflected_pose",
        [](const DhRobot& r, const DhCompliance& d, const Array& q) {
          return to_array(deflected_pose(r, d, sized_vector(q.obj, "q", r.njoints(), "deflected_pose")).homogeneous());
        },
        py::arg("robot"), py::arg("compliance"), py::arg("q"),
        "the tool pose (4x4) at motor angles q with the joints deflected under gravity and the payload "
        "(the engine's exact static deflection)");
  c.def("deflected_poses",
        [](const DhRobot& r, const DhCompliance& d, const Array& Q) {
          const MatrixXd q = joint_samples(Q, r, "deflected_poses");
          const CompliantModel model = to_compliant_model(r, d);
          return pose_stack(q.rows(), [&](Eigen::Index k) { return deflected_pose(model, q.row(k).transpose()); });
        },
        py::arg("robot"), py::arg("compliance"), py::arg("q_samples"),
        "deflected_pose at every row of q_samples (K x n), the compliant model built once: K x 4 x 4");
  c.def("identification_jacobian",
        [](const DhRobot& r, const Array& q, bool orientation, const std::optional<DhCompliance>& compliance) {
          const VectorXd qv = sized_vector(q.obj, "q", r.njoints(), "identification_jacobian");
          return to_array(compliance ? identification_jacobian(r, *compliance, qv, orientation)
                                     : identification_jacobian(r, qv, orientation));
        },
        py::arg("robot"), py::arg("q"), py::arg("orientation") = false, py::arg("compliance") = py::none(),
        "d pose / d parameters at q: 3 x nparams (positions) or 6 x nparams (with the tool's rotation), exact; "
        "with compliance, the linear-spring deflected pose's, with 2 n more columns (k_axis, then k_tilt; per N m/rad)");
  py::class_<CalibrationResult>(c, "CalibrationResult", "What calibrate found.")
      .def_readonly("robot", &CalibrationResult::robot, "the identified DHRobot")
      .def_readonly("parameter_names", &CalibrationResult::parameter_names, "the parameters asked for")
      .def_property_readonly("iterations", [](const CalibrationResult& r) {
        py::list out;
        for (const CalibrationIteration& it : r.iterations)
          out.append(py::dict(py::arg("iteration") = it.iteration, py::arg("cost") = it.cost,
                              py::arg("rms_position") = it.rms_position, py::arg("max_position") = it.max_position,
                              py::arg("lambda") = it.lambda, py::arg("parameters") = to_array(it.parameters),
                              py::arg("stiffness") = to_array(it.stiffness)));
        return out;
      }, "per iteration (0: the nominal robot): cost, rms and max position residual (m), damping, parameters "
         "and (compliance-aware) stiffness")
      .def_property_readonly("estimates", [](const CalibrationResult& r) { return to_array(r.estimates); },
                             "the parameters asked for, identified (parameter_names order; stiffness in N m/rad)")
      .def_property_readonly("standard_errors", [](const CalibrationResult& r) { return to_array(r.standard_errors); },
                             "their standard errors (the covariance's diagonal, square-rooted)")
      .def_readonly("compliance", &CalibrationResult::compliance, "the identified DHCompliance (None: rigid)")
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
           double orientation_weight, int max_iterations, double tolerance, std::optional<double> rank_tolerance,
           const std::optional<DhCompliance>& compliance, const std::string& deflection, bool identify_rigid_null) {
          const char* fn = "calibrate";
          CalibrationOptions o;
          o.parameters = parameters;
          o.compliance = compliance;
          o.identify_rigid_null = identify_rigid_null;
          if (deflection == "linear") o.deflection = CalibrationOptions::Deflection::Linear;
          else if (deflection != "exact")
            throw ArgumentError("calibrate: deflection must be 'exact' or 'linear', not '" + deflection + "'");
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
        py::arg("max_iterations") = 100, py::arg("tolerance") = 1e-12, py::arg("rank_tolerance") = py::none(),
        py::arg("compliance") = py::none(), py::arg("deflection") = "exact",
        py::arg("identify_rigid_null") = false,
        "Levenberg-Marquardt identification of the parameters named (default: theta_offset, d, a, alpha of every "
        "row and the tool position; with compliance, also k_axis[j] and k_tilt[j] of every joint) from joint "
        "samples (K x n) and measured tool positions (K x 3) or poses (K x 4 x 4); unidentifiable combinations "
        "are named and left at nominal. With compliance (a DHCompliance: masses and a starting stiffness) every "
        "prediction is the engine's static deflection under gravity (deflection='exact') or the linear-spring "
        "model ('linear': faster, O(delta^2) from it).");
}

}  // namespace flexdyn_py
