// Python bindings: flexdyn._core. The pure-Python package python/flexdyn
// re-exports these names. Arrays in, numpy arrays out; C++ exceptions become
// Python exceptions (flexdyn.Error and subclasses; ArgumentError is a ValueError).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Eigenvalues>
#include <cstring>
#include <random>

#include "flexdyn/flexdyn.hpp"

namespace py = pybind11;
using namespace flexdyn;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

SE3 se3_from_matrix(const Eigen::Matrix4d& T, const char* what) {
  if (!T.allFinite()) throw ArgumentError(std::string(what) + ": the 4x4 placement has non-finite entries");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw ArgumentError(std::string(what) + ": the rotation block of the 4x4 placement is not a rotation");
  return SE3(R, T.topRightCorner<3, 1>());
}

JointType joint_type_from(const std::string& s) {
  if (s == "revolute") return JointType::Revolute;
  if (s == "revolute_unbounded" || s == "continuous") return JointType::RevoluteUnbounded;
  if (s == "prismatic") return JointType::Prismatic;
  if (s == "free_flyer" || s == "floating") return JointType::FreeFlyer;
  throw ArgumentError("unknown joint type '" + s +
                      "' (expected revolute, revolute_unbounded, prismatic or free_flyer)");
}

ReferenceFrame reference_from(const std::string& s) {
  if (s == "world") return ReferenceFrame::World;
  if (s == "local") return ReferenceFrame::Local;
  if (s == "local_world_aligned") return ReferenceFrame::LocalWorldAligned;
  throw ArgumentError("reference must be 'world', 'local' or 'local_world_aligned', not '" + s + "'");
}

int frame_index(const Model& model, const py::object& frame) {
  if (py::isinstance<py::str>(frame)) return model.frame_id(frame.cast<std::string>(), FrameType::Body);
  if (!py::isinstance<py::int_>(frame))
    throw ArgumentError("frame must be a frame name (str) or index (int), got " +
                        py::str(py::type::of(frame)).cast<std::string>());
  const py::int_ idx = frame.cast<py::int_>();
  if (idx < py::int_(0) || idx >= py::int_(model.nframes()))
    throw ArgumentError("frame index " + py::repr(idx).cast<std::string>() + " out of range [0, " +
                        std::to_string(model.nframes()) + ")");
  return idx.cast<int>();
}

AlignedVector<Vector6<double>> external_forces(const Model& model, const MatrixXd& fext, const char* fn) {
  if (fext.rows() != model.njoints || fext.cols() != 6)
    throw ArgumentError(std::string(fn) + ": fext must have shape (njoints, 6) = (" +
                        std::to_string(model.njoints) + ", 6), got (" + std::to_string(fext.rows()) +
                        ", " + std::to_string(fext.cols()) + ")");
  AlignedVector<Vector6<double>> out(static_cast<std::size_t>(model.njoints));
  for (int i = 0; i < model.njoints; ++i) out[i] = fext.row(i).transpose();
  return out;
}

void check_data(const Model& model, const Data& data, const char* fn) { detail::check_data(model, data, fn); }

/// A 1-D float64 vector from any array-like; ArgumentError naming the argument otherwise.
/// Fast path for contiguous float64 numpy arrays (no numpy import, one memcpy).
VectorXd as_vector(const py::handle& x, const char* name, const std::string& fn) {
  if (x.is_none()) throw ArgumentError(fn + ": " + name + " is None, expected a 1-D array of numbers");
  py::array arr;
  if (py::isinstance<py::array>(x)) {
    arr = py::reinterpret_borrow<py::array>(x);
  } else {
    arr = py::reinterpret_steal<py::array>(py::detail::npy_api::get().PyArray_FromAny_(
        x.ptr(), nullptr, 0, 0, py::detail::npy_api::NPY_ARRAY_ENSUREARRAY_, nullptr));
    if (!arr) {
      PyErr_Clear();
      throw ArgumentError(fn + ": " + name + " is not an array of numbers");
    }
  }
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw ArgumentError(fn + ": " + name + " must be an array of real numbers (got dtype " +
                        py::str(arr.dtype()).cast<std::string>() + ")");
  if (arr.ndim() != 1) {
    std::string shape = "(";
    for (py::ssize_t k = 0; k < arr.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(arr.shape(k));
    shape += ")";
    throw ArgumentError(fn + ": " + name + " must be a 1-D array, got shape " + shape);
  }
  VectorXd out(arr.shape(0));
  if (kind == 'f' && arr.itemsize() == 8 && (arr.flags() & py::array::c_style)) {
    std::memcpy(out.data(), arr.data(), sizeof(double) * static_cast<std::size_t>(out.size()));
    return out;
  }
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(arr);
  for (py::ssize_t k = 0; k < a.shape(0); ++k) out[k] = a.at(k);
  return out;
}

/// A 2-D float64 matrix from any array-like.
MatrixXd as_matrix(const py::handle& x, const char* name, const std::string& fn) {
  py::array arr = py::module_::import("numpy").attr("asarray")(x);
  const std::string kind(1, arr.dtype().kind());
  if ((kind != "f" && kind != "i" && kind != "u") || arr.ndim() != 2)
    throw ArgumentError(fn + ": " + name + " must be a 2-D array of real numbers");
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(arr);
  MatrixXd out(a.shape(0), a.shape(1));
  for (py::ssize_t r = 0; r < a.shape(0); ++r)
    for (py::ssize_t c = 0; c < a.shape(1); ++c) out(r, c) = a.at(r, c);
  return out;
}

/// q checked for finite entries and unit quaternions / (cos, sin) pairs.
VectorXd as_configuration(const Model& model, const py::handle& x, const std::string& fn) {
  VectorXd q = as_vector(x, "q", fn);
  check_configuration(model, q, fn.c_str());
  return q;
}

// ---- closed kinematic chains --------------------------------------------------------------

std::string shape_of(const MatrixXd& M) {
  return "(" + std::to_string(M.rows()) + ", " + std::to_string(M.cols()) + ")";
}

/// x as a vector of exactly n finite entries.
VectorXd sized_vector(const py::handle& x, const char* name, Eigen::Index n, const std::string& fn) {
  VectorXd v = as_vector(x, name, fn);
  if (v.size() != n)
    throw ArgumentError(fn + ": " + name + " has size " + std::to_string(v.size()) + ", expected " + std::to_string(n));
  if (!v.allFinite()) throw ArgumentError(fn + ": " + name + " has non-finite entries");
  return v;
}

/// A link of a closed-link model given by index or name.
int closed_link_arg(const ClosedLinkModel& mo, const py::handle& link, const std::string& fn) {
  if (py::isinstance<py::str>(link)) {
    const std::string n = link.cast<std::string>();
    const int i = mo.link_index(n);
    if (i < 0) throw ModelError(fn + ": no link named '" + n + "'");
    return i;
  }
  if (!py::isinstance<py::int_>(link))
    throw ArgumentError(fn + ": a link must be a link name (str) or index (int), got " +
                        py::str(py::type::of(link)).cast<std::string>());
  const py::int_ idx = link.cast<py::int_>();
  if (idx < py::int_(0) || idx > py::int_(mo.nlinks()))
    throw ArgumentError(fn + ": link index " + py::repr(idx).cast<std::string>() + " out of range [0, " +
                        std::to_string(mo.nlinks()) + "]");
  return idx.cast<int>();
}

/// A joint of a closed-link model given by index or name.
int closed_joint_arg(const ClosedLinkModel& mo, const py::handle& joint, const std::string& fn) {
  if (py::isinstance<py::str>(joint)) {
    const std::string n = joint.cast<std::string>();
    const int j = mo.joint_index(n);
    if (j < 0) throw ModelError(fn + ": no joint named '" + n + "'");
    return j;
  }
  if (!py::isinstance<py::int_>(joint))
    throw ArgumentError(fn + ": a joint must be a joint name (str) or index (int), got " +
                        py::str(py::type::of(joint)).cast<std::string>());
  const py::int_ idx = joint.cast<py::int_>();
  if (idx < py::int_(0) || idx >= py::int_(mo.njoints()))
    throw ArgumentError(fn + ": joint index " + py::repr(idx).cast<std::string>() + " out of range [0, " +
                        std::to_string(mo.njoints()) + ")");
  return idx.cast<int>();
}

/// A frame of a closed-link model (ClosedLinkModel::frames) given by index or name.
int closed_frame_arg(const ClosedLinkModel& mo, const py::handle& frame, const std::string& fn) {
  const int nf = static_cast<int>(mo.frames.size());
  if (py::isinstance<py::str>(frame)) {
    const std::string n = frame.cast<std::string>();
    const int f = mo.frame_index(n);
    if (f < 0) throw ModelError(fn + ": no frame named '" + n + "'");
    return f;
  }
  if (!py::isinstance<py::int_>(frame))
    throw ArgumentError(fn + ": frame must be a frame name (str) or index (int), got " +
                        py::str(py::type::of(frame)).cast<std::string>());
  const py::int_ idx = frame.cast<py::int_>();
  if (idx < py::int_(0) || idx >= py::int_(nf))
    throw ArgumentError(fn + ": frame index " + py::repr(idx).cast<std::string>() + " out of range [0, " +
                        std::to_string(nf) + ")");
  return idx.cast<int>();
}

/// The state was made for this model (sizes) and is finite.
void check_closed_state(const ClosedLinkModel& mo, const ClosedLinkState& x, const std::string& fn) {
  const auto L = static_cast<std::size_t>(mo.nlinks() + 1);
  if (x.r.size() != L || x.v.size() != L || x.w.size() != L || x.R.size() != L || x.theta.size() != mo.nrotors ||
      x.theta_dot.size() != mo.nrotors)
    throw ArgumentError(fn + ": the state does not match the model (" + std::to_string(mo.nlinks()) + " links, " +
                        std::to_string(mo.nrotors) + " rotors; the state has " + std::to_string(x.r.size() - 1) +
                        " links, " + std::to_string(x.theta.size()) + " rotors): use ClosedLinkState(model)");
  for (std::size_t i = 1; i < L; ++i)
    if (!x.r[i].allFinite() || !x.v[i].allFinite() || !x.w[i].allFinite() || !x.R[i].allFinite())
      throw ArgumentError(fn + ": the state of link '" + mo.links[i].name + "' has non-finite entries");
  if (!x.theta.allFinite() || !x.theta_dot.allFinite())
    throw ArgumentError(fn + ": the rotor angles or rates have non-finite entries");
}

void check_closed_data(const ClosedLinkModel& mo, const ClosedLinkData& d, const std::string& fn) {
  if (d.force.size() != static_cast<std::size_t>(mo.nlinks() + 1) || d.d.size() != static_cast<std::size_t>(mo.njoints()) ||
      d.theta_ddot.size() != mo.nrotors)
    throw ArgumentError(fn + ": data was not created for this model (use ClosedLinkData(model))");
}

void check_loop_data(const RigidLoopModel& mo, const LoopData& d, const std::string& fn) {
  if (!d.tree.fits(mo.tree) || !d.tree_dual.fits(mo.tree_dual) || d.Jframe.cols() != mo.nv())
    throw ArgumentError(fn + ": data was not created for this model (use LoopData(model) / model.create_data())");
}

LoopOptions loop_options(double tolerance, int max_iterations, double rank_tolerance, const std::string& fn) {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw ArgumentError(fn + ": tolerance must be positive and finite, got " + std::to_string(tolerance));
  if (max_iterations < 0) throw ArgumentError(fn + ": max_iterations must be >= 0, got " + std::to_string(max_iterations));
  if (!(rank_tolerance >= 0) || !std::isfinite(rank_tolerance))
    throw ArgumentError(fn + ": rank_tolerance must be finite and >= 0, got " + std::to_string(rank_tolerance));
  LoopOptions o;
  o.tolerance = tolerance;
  o.max_iterations = max_iterations;
  o.rank_tolerance = rank_tolerance;
  return o;
}

/// Numpy views of the per-link vectors (or 3x3 matrices) of a state; `base` keeps the state alive.
template <typename T>
py::list link_views(AlignedVector<T>& items, const py::handle& base) {
  py::list out;
  for (auto& item : items) {
    if (T::ColsAtCompileTime == 1)
      out.append(py::array_t<double>({py::ssize_t(3)}, {py::ssize_t(sizeof(double))}, item.data(), base));
    else  // column-major 3x3
      out.append(py::array_t<double>({py::ssize_t(3), py::ssize_t(3)},
                                     {py::ssize_t(sizeof(double)), py::ssize_t(3 * sizeof(double))}, item.data(), base));
  }
  return out;
}

/// Assigns a sequence of L + 1 three-vectors to the per-link vectors in place (the views stay valid).
void set_link_vectors(AlignedVector<Eigen::Vector3d>& items, const py::object& val, const char* name) {
  const std::string fn = std::string("ClosedLinkState.") + name;
  if (!py::isinstance<py::sequence>(val) || py::isinstance<py::str>(val))
    throw ArgumentError(fn + " must be a sequence of " + std::to_string(items.size()) +
                        " 3-vectors (index 0: the base)");
  const py::sequence seq = val.cast<py::sequence>();
  if (static_cast<std::size_t>(py::len(seq)) != items.size())
    throw ArgumentError(fn + " must have " + std::to_string(items.size()) + " entries (the base and every link), got " +
                        std::to_string(py::len(seq)));
  AlignedVector<Eigen::Vector3d> tmp(items.size());
  for (std::size_t i = 0; i < items.size(); ++i)
    tmp[i] = sized_vector(seq[i], ("entry " + std::to_string(i)).c_str(), 3, fn);
  for (std::size_t i = 0; i < items.size(); ++i) items[i] = tmp[i];
}

void set_link_rotations(AlignedVector<Eigen::Matrix3d>& items, const py::object& val) {
  const std::string fn = "ClosedLinkState.R";
  if (!py::isinstance<py::sequence>(val) || py::isinstance<py::str>(val))
    throw ArgumentError(fn + " must be a sequence of " + std::to_string(items.size()) +
                        " 3x3 rotation matrices (index 0: the base)");
  const py::sequence seq = val.cast<py::sequence>();
  if (static_cast<std::size_t>(py::len(seq)) != items.size())
    throw ArgumentError(fn + " must have " + std::to_string(items.size()) + " entries (the base and every link), got " +
                        std::to_string(py::len(seq)));
  AlignedVector<Eigen::Matrix3d> tmp(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const MatrixXd M = as_matrix(seq[i], ("entry " + std::to_string(i)).c_str(), fn);
    if (M.rows() != 3 || M.cols() != 3)
      throw ArgumentError(fn + ": entry " + std::to_string(i) + " must be 3x3, got " + shape_of(M));
    if (!M.allFinite() || (M.transpose() * M - Eigen::Matrix3d::Identity()).norm() > 1e-6 || M.determinant() < 0)
      throw ArgumentError(fn + ": entry " + std::to_string(i) + " is not a rotation matrix");
    tmp[i] = M;
  }
  for (std::size_t i = 0; i < items.size(); ++i) items[i] = tmp[i];
}

/// Rows of per-link (or per-joint) 3-vectors as an (n, 3) array.
MatrixXd stack3(const AlignedVector<Eigen::Vector3d>& items) {
  MatrixXd out(static_cast<Eigen::Index>(items.size()), 3);
  for (std::size_t i = 0; i < items.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = items[i].transpose();
  return out;
}


}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "flexdyn: dynamics of robots with compliant joints (C++ core)";
  m.attr("__version__") = FLEXDYN_VERSION;

  static py::exception<Error> exc_error(m, "Error", PyExc_RuntimeError);
  static py::exception<ModelError> exc_model(m, "ModelError", exc_error.ptr());
  static py::exception<UrdfError> exc_urdf(m, "UrdfError", exc_model.ptr());
  static py::exception<ArgumentError> exc_arg(m, "ArgumentError", PyExc_ValueError);
  static py::exception<ConvergenceError> exc_conv(m, "ConvergenceError", exc_error.ptr());
  static py::exception<SimulationError> exc_sim(m, "SimulationError", exc_error.ptr());
  static py::exception<LoopClosureError> exc_loop(m, "LoopClosureError", exc_error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UrdfError& e) {
      exc_urdf(e.what());
    } catch (const ModelError& e) {
      exc_model(e.what());
    } catch (const ArgumentError& e) {
      exc_arg(e.what());
    } catch (const ConvergenceError& e) {
      exc_conv(e.what());
    } catch (const SimulationError& e) {
      exc_sim(e.what());
    } catch (const LoopClosureError& e) {
      exc_loop(e.what());
    } catch (const Error& e) {
      exc_error(e.what());
    }
  });

  py::class_<Data>(m, "Data", "Scratch space and results of the algorithms for one Model.")
      .def(py::init<const Model&>(), py::arg("model"))
      .def_property_readonly("tau", [](const Data& d) { return d.tau; }, "joint torques of the last rnea")
      .def_property_readonly("ddq", [](const Data& d) { return d.ddq; }, "joint accelerations of the last aba")
      .def_property_readonly("M", [](const Data& d) { return d.M; }, "mass matrix of the last crba")
      .def_property_readonly("nle", [](const Data& d) { return d.nle; })
      .def_property_readonly("g", [](const Data& d) { return d.g; })
      .def_property_readonly("J", [](const Data& d) { return d.J; }, "world-frame joint Jacobians of the last compute_joint_jacobians")
      .def_property_readonly("oMi", [](const Data& d) {
        std::vector<Eigen::Matrix4d> out;
        for (const auto& X : d.oMi) out.push_back(X.homogeneous());
        return out;
      }, "world placement (4x4) of every joint frame, from the last forward_kinematics")
      .def_property_readonly("oMf", [](const Data& d) {
        std::vector<Eigen::Matrix4d> out;
        for (const auto& X : d.oMf) out.push_back(X.homogeneous());
        return out;
      }, "world placement (4x4) of every frame, from the last forward_kinematics")
      .def_property_readonly("v", [](const Data& d) {
        MatrixXd out(d.v.size(), 6);
        for (std::size_t i = 0; i < d.v.size(); ++i) out.row(i) = d.v[i].transpose();
        return out;
      }, "spatial velocity [v; w] of every joint frame, in that frame (njoints x 6)")
      .def_property_readonly("a", [](const Data& d) {
        MatrixXd out(d.a.size(), 6);
        for (std::size_t i = 0; i < d.a.size(); ++i) out.row(i) = d.a[i].transpose();
        return out;
      }, "spatial acceleration (without gravity) of every joint frame, in that frame (njoints x 6), "
         "from forward_kinematics(model, data, q, v, a)");

  py::class_<Model>(m, "Model", "What the robot is: joints, bodies, frames, gravity.")
      .def(py::init<>())
      .def_readonly("nq", &Model::nq)
      .def_readonly("nv", &Model::nv)
      .def_readonly("njoints", &Model::njoints, "number of joints including the universe (joint 0)")
      .def_property_readonly("nframes", &Model::nframes)
      .def_readwrite("name", &Model::name)
      .def_property_readonly("joint_names", [](const Model& mo) {
        return std::vector<std::string>(mo.names.begin() + 1, mo.names.end());
      }, "names of the moving joints, in model order (the universe is joint 0 and not listed)")
      .def_property_readonly("frame_names", [](const Model& mo) {
        std::vector<std::string> out;
        for (const auto& f : mo.frames) out.push_back(f.name);
        return out;
      })
      .def_property_readonly("frame_types", [](const Model& mo) {
        std::vector<std::string> out;
        for (const auto& f : mo.frames) out.push_back(frame_type_name(f.type));
        return out;
      })
      .def_property_readonly("frame_parents", [](const Model& mo) {
        std::vector<int> out;
        for (const auto& f : mo.frames) out.push_back(f.parent_joint);
        return out;
      }, "parent joint index of every frame")
      .def_property_readonly("joint_types", [](const Model& mo) {
        std::vector<std::string> out;
        for (int i = 1; i < mo.njoints; ++i) out.push_back(joint_type_name(mo.joints[i].type));
        return out;
      })
      .def_property_readonly("joint_axes", [](const Model& mo) {
        std::vector<Eigen::Vector3d> out;
        for (int i = 1; i < mo.njoints; ++i) out.push_back(mo.joints[i].axis);
        return out;
      }, "unit axis of every moving joint in its joint frame (free flyers: unused)")
      .def_readonly("parents", &Model::parents, "parent joint index of every joint (joint 0: universe)")
      .def_property_readonly("idx_q", [](const Model& mo) {
        std::vector<int> out;
        for (int i = 1; i < mo.njoints; ++i) out.push_back(mo.joints[i].idx_q);
        return out;
      })
      .def_property_readonly("idx_v", [](const Model& mo) {
        std::vector<int> out;
        for (int i = 1; i < mo.njoints; ++i) out.push_back(mo.joints[i].idx_v);
        return out;
      })
      .def_property("gravity",
          [](const Model& mo) { return Eigen::Vector3d(mo.gravity.head<3>()); },
          [](Model& mo, const py::object& x) {
            const VectorXd g = as_vector(x, "gravity", "Model.gravity");
            if (g.size() != 3 || !g.allFinite())
              throw ArgumentError("Model.gravity must be 3 finite numbers (m/s^2)");
            mo.gravity.head<3>() = g;
            mo.gravity.tail<3>().setZero();
          },
          "gravity acceleration in the world frame (m/s^2), default (0, 0, -9.81)")
      .def_property("lower_position_limit", [](const Model& mo) { return mo.lower_position_limit; },
          [](Model& mo, const py::object& x) {
            const VectorXd val = as_vector(x, "lower_position_limit", "Model.lower_position_limit");
            if (val.size() != mo.nq)
              throw ArgumentError("Model.lower_position_limit must have size nq = " + std::to_string(mo.nq) + ", got " + std::to_string(val.size()));
            mo.lower_position_limit = val;
          })
      .def_property("upper_position_limit", [](const Model& mo) { return mo.upper_position_limit; },
          [](Model& mo, const py::object& x) {
            const VectorXd val = as_vector(x, "upper_position_limit", "Model.upper_position_limit");
            if (val.size() != mo.nq)
              throw ArgumentError("Model.upper_position_limit must have size nq = " + std::to_string(mo.nq) + ", got " + std::to_string(val.size()));
            mo.upper_position_limit = val;
          })
      .def_property("velocity_limit", [](const Model& mo) { return mo.velocity_limit; },
          [](Model& mo, const py::object& x) {
            const VectorXd val = as_vector(x, "velocity_limit", "Model.velocity_limit");
            if (val.size() != mo.nv)
              throw ArgumentError("Model.velocity_limit must have size nv = " + std::to_string(mo.nv) + ", got " + std::to_string(val.size()));
            mo.velocity_limit = val;
          })
      .def_property("effort_limit", [](const Model& mo) { return mo.effort_limit; },
          [](Model& mo, const py::object& x) {
            const VectorXd val = as_vector(x, "effort_limit", "Model.effort_limit");
            if (val.size() != mo.nv)
              throw ArgumentError("Model.effort_limit must have size nv = " + std::to_string(mo.nv) + ", got " + std::to_string(val.size()));
            mo.effort_limit = val;
          })
      .def_property("damping", [](const Model& mo) { return mo.damping; },
          [](Model& mo, const py::object& x) {
            const VectorXd val = as_vector(x, "damping", "Model.damping");
            if (val.size() != mo.nv)
              throw ArgumentError("Model.damping must have size nv = " + std::to_string(mo.nv) + ", got " + std::to_string(val.size()));
            mo.damping = val;
          })
      .def_property("friction", [](const Model& mo) { return mo.friction; },
          [](Model& mo, const py::object& x) {
            const VectorXd val = as_vector(x, "friction", "Model.friction");
            if (val.size() != mo.nv)
              throw ArgumentError("Model.friction must have size nv = " + std::to_string(mo.nv) + ", got " + std::to_string(val.size()));
            mo.friction = val;
          })
      .def_property_readonly("warnings", [](const Model& mo) { return mo.warnings; },
          "what the loader accepted but you should read (e.g. physically inconsistent URDF inertias), "
          "one message per item naming file, line, link and values")
      .def("create_data", [](const Model& mo) { return Data(mo); })
      .def("joint_id", &Model::joint_id, py::arg("name"))
      .def("frame_id", [](const Model& mo, const std::string& n) { return mo.frame_id(n, FrameType::Body); },
           py::arg("name"), "frame index by name (a body frame wins when a joint has the same name)")
      .def("body_mass", [](const Model& mo, int j) { mo.check_joint_index(j, "body_mass"); return mo.inertias[j].mass; })
      .def("body_com", [](const Model& mo, int j) { mo.check_joint_index(j, "body_com"); return mo.inertias[j].com; })
      .def("body_inertia", [](const Model& mo, int j) {
        mo.check_joint_index(j, "body_inertia");
        return mo.inertias[j].matrix();
      }, "6x6 spatial inertia of the body carried by joint j, in its joint frame")
      .def("add_joint",
          [](Model& mo, int parent, const std::string& type, const Eigen::Vector3d& axis,
             const Eigen::Matrix4d& placement, const std::string& name) {
            const JointType t = joint_type_from(type);
            return mo.add_joint(parent, JointModelTpl<double>::make(t, axis), se3_from_matrix(placement, "add_joint"), name);
          },
          py::arg("parent"), py::arg("type"), py::arg("axis") = Eigen::Vector3d::UnitZ(),
          py::arg("placement") = Eigen::Matrix4d::Identity(), py::arg("name"),
          "Adds a joint under joint `parent` placed at `placement` (4x4) in the parent joint frame; returns its index.")
      .def("append_body",
          [](Model& mo, int joint, double mass, const Eigen::Vector3d& com, const Eigen::Matrix3d& I,
             const Eigen::Matrix4d& placement) {
            if (!(mass >= 0) || !std::isfinite(mass))
              throw ModelError("append_body: mass must be finite and >= 0, got " + std::to_string(mass));
            if ((I - I.transpose()).norm() > 1e-9 * (1 + I.norm()))
              throw ModelError("append_body: rotational inertia is not symmetric");
            const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
            if (ev[0] < -1e-12 * (1 + ev.cwiseAbs().maxCoeff()))
              throw ModelError("append_body: rotational inertia is not positive semi-definite");
            if (ev[0] + ev[1] < ev[2] * (1 - 1e-9) - 1e-15)
              throw ModelError("append_body: rotational inertia violates the triangle inequality");
            mo.append_body(joint, Inertia(mass, com, I), se3_from_matrix(placement, "append_body"));
          },
          py::arg("joint"), py::arg("mass"), py::arg("com"), py::arg("inertia"),
          py::arg("placement") = Eigen::Matrix4d::Identity(),
          "Rigidly attaches a body (mass, centre of mass, 3x3 inertia about the CoM) to a joint.")
      .def("add_frame",
          [](Model& mo, const std::string& name, int joint, const Eigen::Matrix4d& placement) {
            FrameTpl<double> f;
            f.name = name;
            f.parent_joint = joint;
            f.placement = se3_from_matrix(placement, "add_frame");
            f.type = FrameType::Operational;
            return mo.add_frame(f);
          },
          py::arg("name"), py::arg("joint"), py::arg("placement") = Eigen::Matrix4d::Identity())
      .def("__repr__", [](const Model& mo) {
        return "<flexdyn.Model '" + mo.name + "' nq=" + std::to_string(mo.nq) + " nv=" +
               std::to_string(mo.nv) + " joints=" + std::to_string(mo.njoints - 1) + ">";
      });

  // ---- compliant joints -----------------------------------------------------------------
  py::class_<CompliantJointParams>(m, "CompliantJointParams",
      "Spring-dashpot, backlash and actuator parameters of one compliant joint (joint frame).")
      .def(py::init<>())
      .def_static("isotropic", &CompliantJointParams::isotropic, py::arg("k_t"), py::arg("c_t"),
                  py::arg("k_r"), py::arg("c_r"))
      .def_readwrite("K_t", &CompliantJointParams::K_t, "translational stiffness 3x3 (N/m)")
      .def_readwrite("B_t", &CompliantJointParams::B_t, "translational damping 3x3 (N s/m)")
      .def_readwrite("K_r", &CompliantJointParams::K_r, "rotational stiffness 3x3 (N m/rad)")
      .def_readwrite("B_r", &CompliantJointParams::B_r, "rotational damping 3x3 (N m s/rad)")
      .def_readwrite("backlash", &CompliantJointParams::backlash, "clearance about the joint axis (rad)")
      .def_property("backlash_law",
          [](const CompliantJointParams& p) {
            return std::string(p.backlash_law == BacklashLaw::PiecewiseLinear ? "piecewise_linear"
                               : p.backlash_law == BacklashLaw::Hertz         ? "hertz"
                                                                              : "continuous_torque");
          },
          [](CompliantJointParams& p, const std::string& s) {
            if (s == "piecewise_linear") p.backlash_law = BacklashLaw::PiecewiseLinear;
            else if (s == "hertz") p.backlash_law = BacklashLaw::Hertz;
            else if (s == "continuous_torque") p.backlash_law = BacklashLaw::ContinuousTorque;
            else throw ArgumentError("backlash_law must be 'piecewise_linear', 'hertz' or 'continuous_torque', not '" + s + "'");
          })
      .def_readwrite("hertz_stiffness", &CompliantJointParams::hertz_stiffness)
      .def_readwrite("hertz_exponent", &CompliantJointParams::hertz_exponent)
      .def_readwrite("hunt_crossley", &CompliantJointParams::hunt_crossley)
      .def_property("drive",
          [](const CompliantJointParams& p) {
            return std::string(p.drive == DriveType::Gear ? "gear" : p.drive == DriveType::Direct ? "direct" : "passive");
          },
          [](CompliantJointParams& p, const std::string& s) {
            if (s == "gear") p.drive = DriveType::Gear;
            else if (s == "direct") p.drive = DriveType::Direct;
            else if (s == "passive") p.drive = DriveType::Passive;
            else throw ArgumentError("drive must be 'gear', 'direct' or 'passive', not '" + s + "'");
          })
      .def_readwrite("rotor_inertia", &CompliantJointParams::rotor_inertia)
      .def_readwrite("rotor_damping", &CompliantJointParams::rotor_damping)
      .def_readwrite("gear_ratio", &CompliantJointParams::gear_ratio)
      .def_readwrite("motor_constant", &CompliantJointParams::motor_constant)
      .def_readwrite("kp", &CompliantJointParams::kp, "PD gain k_p (1/rad), seed Fig 8.4")
      .def_readwrite("kv", &CompliantJointParams::kv, "PD gain k_v (s/rad), seed Fig 8.4");

  py::class_<CompliantData>(m, "CompliantData")
      .def(py::init<const CompliantModel&>())
      .def_property_readonly("tau", [](const CompliantData& d) { return d.tau; })
      .def_property_readonly("data", [](const CompliantData& d) { return d.data; })
      .def("deformation", [](const CompliantData& d, int joint) {
        if (joint < 1 || joint >= static_cast<int>(d.springs.size()))
          throw ArgumentError("deformation: joint index " + std::to_string(joint) + " out of range");
        const auto& s = d.springs[joint];
        return py::dict(py::arg("d") = s.d, py::arg("delta") = s.delta, py::arg("force") = s.force,
                        py::arg("moment") = s.moment, py::arg("potential") = s.potential);
      }, py::arg("joint"), "translational and rotational deformation of a rigid-model joint index, from the last call");

  py::class_<CompliantModel>(m, "CompliantModel",
      "A robot with compliant joints: the rigid model plus per-joint CompliantJointParams.")
      .def(py::init([](const Model& rigid, const py::dict& spec) {
             std::vector<bool> is(static_cast<std::size_t>(rigid.njoints), false);
             std::vector<CompliantJointParams> par(static_cast<std::size_t>(rigid.njoints));
             for (const auto& kv : spec) {
               const int j = rigid.joint_id(kv.first.cast<std::string>());
               is[j] = true;
               par[j] = kv.second.cast<CompliantJointParams>();
             }
             return CompliantModel(rigid, is, par);
           }),
           py::arg("rigid"), py::arg("compliance"),
           "compliance: {joint name: CompliantJointParams} for the compliant joints; others stay rigid")
      .def_property_readonly("rigid", [](const CompliantModel& c) { return c.rigid; })
      .def_property_readonly("augmented", [](const CompliantModel& c) { return c.augmented; })
      .def_property_readonly("nq", &CompliantModel::nq)
      .def_property_readonly("nv", &CompliantModel::nv)
      .def_property_readonly("nu", &CompliantModel::nu)
      .def("params", [](const CompliantModel& c, const std::string& joint) {
        const int j = c.rigid.joint_id(joint);
        if (!c.compliant[j]) throw ModelError("joint '" + joint + "' is rigid");
        return c.params[j];
      }, py::arg("joint"))
      .def_property_readonly("compliant_joints", [](const CompliantModel& c) {
        std::vector<std::string> out;
        for (int i = 1; i < c.rigid.njoints; ++i) if (c.compliant[i]) out.push_back(c.rigid.names[i]);
        return out;
      })
      .def_readonly("link_joint", &CompliantModel::link_joint)
      .def_readonly("rotor_joint", &CompliantModel::rotor_joint)
      .def("create_data", [](const CompliantModel& c) { return CompliantData(c); })
      .def("undeformed_configuration", &CompliantModel::undeformed_configuration, py::arg("q_rigid"))
      .def("undeformed_velocity", &CompliantModel::undeformed_velocity, py::arg("q_rigid"), py::arg("v_rigid"));

  m.def("compliant_forward_dynamics",
        [](const CompliantModel& c, CompliantData& d, const py::object& q_, const py::object& v_, const py::object& u_) -> VectorXd {
        const VectorXd q = as_vector(q_, "q", "compliant_forward_dynamics");
        const VectorXd v = as_vector(v_, "v", "compliant_forward_dynamics");
        const VectorXd u = as_vector(u_, "u", "compliant_forward_dynamics");
          return compliant_forward_dynamics(c, d, q, v, u);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"),
        "Accelerations of the augmented tree (links as free bodies tied by springs, rotors).");
  m.def("compliant_generalized_forces",
        [](const CompliantModel& c, CompliantData& d, const py::object& q_, const py::object& v_, const py::object& u_) -> VectorXd {
        const VectorXd q = as_vector(q_, "q", "compliant_generalized_forces");
        const VectorXd v = as_vector(v_, "v", "compliant_generalized_forces");
        const VectorXd u = as_vector(u_, "u", "compliant_generalized_forces");
          return compliant_generalized_forces(c, d, q, v, u);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"));
  m.def("compliant_inverse_dynamics",
        [](const CompliantModel& c, CompliantData& d, const py::object& q_, const py::object& v_, const py::object& a_) {
          const VectorXd q = as_vector(q_, "q", "compliant_inverse_dynamics");
          const VectorXd v = as_vector(v_, "v", "compliant_inverse_dynamics");
          const VectorXd a = as_vector(a_, "qdd_motor", "compliant_inverse_dynamics");
          const VectorXd u = compliant_inverse_dynamics(c, d, q, v, a);
          return py::make_tuple(u, VectorXd(d.data.ddq));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("qdd_motor"),
        "Motor inputs u (size nu) and accelerations of every augmented coordinate (the links' deformation "
        "accelerations included) when the motors follow the prescribed motor-side accelerations.");
  m.def("sensed_configuration",
        [](const CompliantModel& c, const py::object& q_) -> VectorXd {
          return sensed_configuration(c, as_vector(q_, "q", "sensed_configuration"));
        },
        py::arg("model"), py::arg("q"), "Motor-side joint angles read by the sensors (rigid-model configuration).");
  m.def("end_effector_error",
        [](const CompliantModel& c, const py::object& q_, const std::string& frame) {
          const EndEffectorError e = end_effector_error(c, as_vector(q_, "q", "end_effector_error"), frame);
          return py::dict(py::arg("actual") = e.actual.homogeneous(), py::arg("sensed") = e.sensed.homogeneous(),
                          py::arg("position") = e.position, py::arg("orientation") = e.orientation);
        },
        py::arg("model"), py::arg("q"), py::arg("frame"),
        "Actual pose of a frame versus the pose the joint-angle sensors report: position error (m) and "
        "orientation error log(R_actual R_sensed^T) (rad), world axes.");
  m.def("compliant_energy",
        [](const CompliantModel& c, CompliantData& d, const py::object& q_, const py::object& v_, const py::object& u_) {
        const VectorXd q = as_vector(q_, "q", "compliant_energy");
        const VectorXd v = as_vector(v_, "v", "compliant_energy");
        const VectorXd u = as_vector(u_, "u", "compliant_energy");
          const CompliantEnergy e = compliant_energy(c, d, q, v, u);
          return py::dict(py::arg("kinetic") = e.kinetic, py::arg("gravity") = e.gravity,
                          py::arg("elastic") = e.elastic, py::arg("total") = e.total,
                          py::arg("motor_power") = e.motor_power, py::arg("dissipation") = e.dissipation);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"));

  m.def("static_deflection",
      [](const CompliantModel& c, const py::object& q_, const std::string& method, double tol, int max_iter,
         const py::object& frame, const py::object& wrench) {
        StaticDeflectionOptions o;
        if (method == "newton") o.method = StaticDeflectionOptions::Method::Newton;
        else if (method == "fixed_point") o.method = StaticDeflectionOptions::Method::FixedPoint;
        else throw ArgumentError("static_deflection: method must be 'newton' or 'fixed_point', not '" + method + "'");
        o.tolerance = tol;
        o.max_iterations = max_iter;
        if (!frame.is_none()) {
          o.frame = frame_index(c.augmented, frame);
          const VectorXd w = as_vector(wrench, "wrench", "static_deflection");
          if (w.size() != 6) throw ArgumentError("static_deflection: wrench must be [fx fy fz mx my mz]");
          o.wrench = w;
        }
        const StaticDeflectionResult r = static_deflection(c, as_vector(q_, "q_rigid", "static_deflection"), o);
        return py::dict(py::arg("q") = r.q, py::arg("u") = r.u, py::arg("iterations") = r.iterations,
                        py::arg("residual") = r.residual, py::arg("residual_history") = r.residual_history);
      },
      py::arg("model"), py::arg("q_rigid"), py::arg("method") = "newton", py::arg("tol") = 1e-9,
      py::arg("max_iterations") = 50, py::arg("frame") = py::none(), py::arg("wrench") = py::none(),
      "Static equilibrium under gravity (and a wrench [force; moment], world axes, at a frame) with the motor "
      "angles held at q_rigid. Returns q (augmented), u (holding motor torques), iterations, residual.");

  // ---- the seed's small-deformation formulation ----------------------------------------
  py::class_<SmallDeformationData>(m, "SmallDeformationData")
      .def(py::init<const SmallDeformationModel&>())
      .def_property_readonly("xdd", [](const SmallDeformationData& d) { return d.xdd; })
      .def_property_readonly("u", [](const SmallDeformationData& d) { return d.u; });
  py::class_<SmallDeformationModel>(m, "SmallDeformationModel",
      "The seed's small-deformation formulation of a CompliantModel whose joints are all compliant: "
      "first-order deformation kinematics, links as free bodies. State x and rate xd: 7 numbers per joint, "
      "[q, d (3), delta (3)] in the joint's axis frame (the URDF joint frame turned so the axis is z).")
      .def(py::init<const CompliantModel&>(), py::arg("compliant_model"))
      .def_property_readonly("compliant", [](const SmallDeformationModel& s) { return s.compliant; })
      .def_property_readonly("n", &SmallDeformationModel::n)
      .def_property_readonly("nx", &SmallDeformationModel::nx)
      .def("axis_frame", [](const SmallDeformationModel& s, int joint) -> Eigen::Matrix3d {
            if (joint < 1 || joint > s.n()) throw ArgumentError("axis_frame: joint index out of range");
            return s.joints[static_cast<std::size_t>(joint)].R_axis;
          }, py::arg("joint"), "Rotation of joint's axis frame in its URDF joint frame (joint: 1..n).")
      .def("create_data", [](const SmallDeformationModel& s) { return SmallDeformationData(s); })
      .def("undeformed_state", &SmallDeformationModel::undeformed_state, py::arg("q_rigid"))
      .def("undeformed_rate", &SmallDeformationModel::undeformed_rate, py::arg("v_rigid"));
  m.def("small_deformation_forward_dynamics",
        [](const SmallDeformationModel& s, SmallDeformationData& d, const py::object& x_, const py::object& xd_,
           const py::object& u_) -> VectorXd {
          const char* fn = "small_deformation_forward_dynamics";
          return small_deformation_forward_dynamics<double>(s, d, as_vector(x_, "x", fn), as_vector(xd_, "xd", fn),
                                                            as_vector(u_, "u", fn));
        },
        py::arg("model"), py::arg("data"), py::arg("x"), py::arg("xd"), py::arg("u"),
        "Rate of the state rate (seed ch. 8, Fig 8.2) for motor inputs u (gear: rotor torque; direct: axial torque).");
  m.def("small_deformation_inverse_dynamics",
        [](const SmallDeformationModel& s, SmallDeformationData& d, const py::object& x_, const py::object& xd_,
           const py::object& a_) {
          const char* fn = "small_deformation_inverse_dynamics";
          const VectorXd u = small_deformation_inverse_dynamics<double>(s, d, as_vector(x_, "x", fn),
                                                                        as_vector(xd_, "xd", fn), as_vector(a_, "qdd", fn));
          return py::make_tuple(u, VectorXd(d.xdd));
        },
        py::arg("model"), py::arg("data"), py::arg("x"), py::arg("xd"), py::arg("qdd"),
        "Seed ch. 7: motor inputs u and the state's rate of rate (deformation accelerations) when the motor-side "
        "angles follow the prescribed accelerations qdd.");
  m.def("small_static_deflection",
        [](const SmallDeformationModel& s, const py::object& q_, double tol, int max_iter) {
          const SmallStaticDeflectionResult r =
              small_static_deflection(s, as_vector(q_, "q_rigid", "small_static_deflection"), tol, max_iter);
          return py::dict(py::arg("x") = r.x, py::arg("u") = r.u, py::arg("iterations") = r.iterations,
                          py::arg("residual") = r.residual, py::arg("residual_history") = r.residual_history);
        },
        py::arg("model"), py::arg("q_rigid"), py::arg("tol") = 1e-10, py::arg("max_iterations") = 50);
  m.def("small_to_exact_state",
        [](const SmallDeformationModel& s, const py::object& x_, const py::object& xd_) {
          VectorXd q, v;
          small_to_exact_state(s, as_vector(x_, "x", "small_to_exact_state"), as_vector(xd_, "xd", "small_to_exact_state"), q, v);
          return py::make_tuple(q, v);
        },
        py::arg("model"), py::arg("x"), py::arg("xd"),
        "(q, v) of model.compliant with the same deformation (R_D = exp(delta)).");
  m.def("exact_to_small_state",
        [](const SmallDeformationModel& s, const py::object& q_, const py::object& v_) {
          VectorXd x, xd;
          exact_to_small_state(s, as_vector(q_, "q", "exact_to_small_state"), as_vector(v_, "v", "exact_to_small_state"), x, xd);
          return py::make_tuple(x, xd);
        },
        py::arg("model"), py::arg("q"), py::arg("v"));

  // ---- simulation: trajectories, controllers, simulate() -------------------------------------
  py::class_<Trajectory, std::shared_ptr<Trajectory>>(m, "Trajectory")
      .def_property_readonly("size", &Trajectory::size)
      .def("__call__", [](const Trajectory& tr, double t) {
            const TrajectoryPoint p = tr(t);
            return py::make_tuple(p.q, p.qd, p.qdd);
          }, py::arg("t"), "(q, qd, qdd) at time t");
  py::class_<PointToPointTrajectory, Trajectory, std::shared_ptr<PointToPointTrajectory>>(m, "PointToPointTrajectory",
      "From q0 to q1 in `duration` seconds starting at t0, with the acceleration profile 'second_degree' (the "
      "seed's), 'bang_bang' or 'triangular'.")
      .def(py::init([](const py::object& q0, const py::object& q1, double T, const std::string& profile, double t0) {
             return std::make_shared<PointToPointTrajectory>(as_vector(q0, "q0", "PointToPointTrajectory"),
                                                             as_vector(q1, "q1", "PointToPointTrajectory"), T,
                                                             acceleration_profile_from_string(profile), t0);
           }),
           py::arg("q0"), py::arg("q1"), py::arg("duration"), py::arg("profile") = "second_degree", py::arg("t0") = 0.0);
  py::class_<SplineTrajectory, Trajectory, std::shared_ptr<SplineTrajectory>>(m, "SplineTrajectory",
      "Natural cubic spline through points (K x n) at strictly increasing times (K).")
      .def(py::init([](const py::object& t, const py::object& pts) {
             return std::make_shared<SplineTrajectory>(as_vector(t, "times", "SplineTrajectory"),
                                                       as_matrix(pts, "points", "SplineTrajectory"));
           }),
           py::arg("times"), py::arg("points"));
  py::class_<Controller, std::shared_ptr<Controller>>(m, "Controller");
  py::class_<PDController, Controller, std::shared_ptr<PDController>>(m, "PDController",
      "Seed Fig 8.4: u = k_m (k_p s (q_d - q) - k_v s q_dot), s = N for gear drive; gains from the model "
      "(kp, kv, motor_constant), adjustable; optional rigid gravity feed-forward.")
      .def(py::init<const SmallDeformationModel&, std::shared_ptr<const Trajectory>, bool, bool>(), py::arg("model"),
           py::arg("desired"), py::arg("gravity_compensation") = false, py::arg("velocity_feedforward") = false,
           py::keep_alive<1, 2>())
      .def_readwrite("kp", &PDController::kp)
      .def_readwrite("kv", &PDController::kv)
      .def_readwrite("km", &PDController::km)
      .def_readwrite("scale", &PDController::scale);
  py::class_<ComputedTorqueController, Controller, std::shared_ptr<ComputedTorqueController>>(m, "ComputedTorqueController",
      "u = (M(q) (qdd_d + kv (qd_d - qd) + kp (q_d - q)) + h) / s on the rigid model with the rotors.")
      .def(py::init<const SmallDeformationModel&, std::shared_ptr<const Trajectory>, double, double>(), py::arg("model"),
           py::arg("desired"), py::arg("kp"), py::arg("kv"), py::keep_alive<1, 2>());

  auto sim_options = [](const std::string& method, double rtol, double atol, double step, double max_step,
                        long max_steps, const std::string& jacobian, const std::string& solver, bool events,
                        double rate_atol) {
    SimulationOptions o;
    o.rate_atol = rate_atol;
    o.method = simulation_method_from_string(method);
    o.rtol = rtol;
    o.atol = atol;
    o.step = step;
    o.max_step = max_step;
    o.max_steps = max_steps;
    if (jacobian == "autodiff") o.jacobian = SimulationOptions::Jacobian::Autodiff;
    else if (jacobian == "finite_difference") o.jacobian = SimulationOptions::Jacobian::FiniteDifference;
    else throw ArgumentError("simulate: jacobian must be 'autodiff' or 'finite_difference', not '" + jacobian + "'");
    if (solver == "reduced_band") o.linear_solver = SimulationOptions::LinearSolver::ReducedBand;
    else if (solver == "band") o.linear_solver = SimulationOptions::LinearSolver::Band;
    else if (solver == "dense") o.linear_solver = SimulationOptions::LinearSolver::Dense;
    else if (solver == "sparse" || solver == "klu") o.linear_solver = SimulationOptions::LinearSolver::Sparse;
    else throw ArgumentError("simulate: linear_solver must be 'reduced_band', 'band', 'dense' or 'sparse', not '" + solver + "'");
    o.backlash_events = events;
    return o;
  };
  auto sim_stats = [](const SimulationStats& s) {
    return py::dict(py::arg("steps") = s.steps, py::arg("rhs_evals") = s.rhs_evals,
                    py::arg("jacobian_evals") = s.jacobian_evals, py::arg("linear_setups") = s.linear_setups,
                    py::arg("error_test_failures") = s.error_test_failures,
                    py::arg("nonlinear_iterations") = s.nonlinear_iterations,
                    py::arg("nonlinear_convergence_failures") = s.nonlinear_convergence_failures,
                    py::arg("wall_time") = s.wall_time);
  };
  auto sim_result = [sim_stats](const SimulationResult& r) {
    py::list ev;
    for (const auto& e : r.events) ev.append(py::make_tuple(e.t, e.joint, e.contact ? "contact" : "separation"));
    return py::dict(py::arg("t") = r.t, py::arg("x") = r.x, py::arg("xd") = r.xd, py::arg("u") = r.u,
                    py::arg("events") = ev, py::arg("stats") = sim_stats(r.stats));
  };
  // a flexdyn controller as it is, or a Python callable f(t, x, xd) -> u (n inputs) wrapped
  auto as_controller = [](const py::object& controller, int n, const char* fn) -> std::shared_ptr<Controller> {
    if (py::isinstance<Controller>(controller)) return controller.cast<std::shared_ptr<Controller>>();
    if (!PyCallable_Check(controller.ptr()))
      throw ArgumentError(std::string(fn) + ": controller must be a flexdyn controller or a callable f(t, x, xd) -> u");
    const std::string name(fn);
    return std::make_shared<CallbackController>(
        [controller, n, name](double time, const VectorXd& xs, const VectorXd& xds, VectorXd& u) {
          u = as_vector(controller(time, xs, xds), "u returned by the controller", name.c_str());
          if (u.size() != n)
            throw ArgumentError(name + ": the controller returned " + std::to_string(u.size()) + " inputs, expected " +
                                std::to_string(n));
        });
  };
  m.def("simulate",
        [sim_options, sim_result, as_controller](const SmallDeformationModel& sm, const py::object& x0, const py::object& xd0,
                                  const py::object& t, const py::object& controller, const std::string& method,
                                  double rtol, double atol, double step, double max_step, long max_steps,
                                  const std::string& jacobian, const std::string& solver, bool events, double rate_atol) {
          const char* fn = "simulate";
          const SimulationOptions o =
              sim_options(method, rtol, atol, step, max_step, max_steps, jacobian, solver, events, rate_atol);
          const VectorXd x = as_vector(x0, "x0", fn), xd = as_vector(xd0, "xd0", fn), tt = as_vector(t, "t", fn);
          const std::shared_ptr<Controller> c = as_controller(controller, sm.n(), fn);
          return sim_result(simulate(sm, x, xd, tt, *c, o));
        },
        py::arg("model"), py::arg("x0"), py::arg("xd0"), py::arg("t"), py::arg("controller"),
        py::arg("method") = "cvode", py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10, py::arg("step") = 5e-5,
        py::arg("max_step") = 0.0, py::arg("max_steps") = 500000, py::arg("jacobian") = "autodiff",
        py::arg("linear_solver") = "reduced_band", py::arg("backlash_events") = false, py::arg("rate_atol") = -1.0,
        "Forward dynamics of the small-deformation model from (x0, xd0) at t[0], output at every t. method: "
        "'cvode' (BDF), 'rk4' or 'newmark' (fixed `step`). Returns t, x, xd, u (rows per output time), events "
        "[(t, joint, 'contact'|'separation')] and stats.");
  m.def("simulate_prescribed",
        [sim_options, sim_result](const SmallDeformationModel& sm, const Trajectory& motion, const py::object& x0,
                                  const py::object& xd0, const py::object& t, const std::string& method, double rtol,
                                  double atol, double step, double max_step, long max_steps,
                                  const std::string& jacobian, const std::string& solver, bool events, double rate_atol) {
          const char* fn = "simulate_prescribed";
          const SimulationOptions o =
              sim_options(method, rtol, atol, step, max_step, max_steps, jacobian, solver, events, rate_atol);
          const VectorXd x = as_vector(x0, "x0", fn), xd = as_vector(xd0, "xd0", fn), tt = as_vector(t, "t", fn);
          SimulationResult r;
          {
            py::gil_scoped_release release;
            r = simulate_prescribed(sm, motion, x, xd, tt, o);
          }
          return sim_result(r);
        },
        py::arg("model"), py::arg("motion"), py::arg("x0"), py::arg("xd0"), py::arg("t"),
        py::arg("method") = "cvode", py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10, py::arg("step") = 5e-5,
        py::arg("max_step") = 0.0, py::arg("max_steps") = 500000, py::arg("jacobian") = "autodiff",
        py::arg("linear_solver") = "reduced_band", py::arg("backlash_events") = false, py::arg("rate_atol") = -1.0,
        "Seed ch. 7: the motors follow `motion` exactly and the deformations are integrated; u holds the motor "
        "inputs that make them follow (inverse dynamics).");

  m.def("simulate_exact",
        [sim_options, sim_stats, as_controller](const SmallDeformationModel& sm, const py::object& q0, const py::object& v0,
                                 const py::object& t, const py::object& controller, const std::string& method,
                                 double rtol, double atol, double step, double max_step, long max_steps,
                                 const std::string& jacobian, const std::string& solver, bool events, double rate_atol) {
          const char* fn = "simulate_exact";
          const SimulationOptions o =
              sim_options(method, rtol, atol, step, max_step, max_steps, jacobian, solver, events, rate_atol);
          const VectorXd q = as_vector(q0, "q0", fn), v = as_vector(v0, "v0", fn), tt = as_vector(t, "t", fn);
          auto result = [&sim_stats](const ExactSimulationResult& r) {
            py::list ev;
            for (const auto& e : r.events) ev.append(py::make_tuple(e.t, e.joint, e.contact ? "contact" : "separation"));
            return py::dict(py::arg("t") = r.t, py::arg("q") = r.q, py::arg("v") = r.v, py::arg("u") = r.u,
                            py::arg("events") = ev, py::arg("stats") = sim_stats(r.stats));
          };
          const std::shared_ptr<Controller> c = as_controller(controller, sm.n(), fn);
          return result(simulate_exact(sm, q, v, tt, *c, o));
        },
        py::arg("model"), py::arg("q0"), py::arg("v0"), py::arg("t"), py::arg("controller"),
        py::arg("method") = "cvode", py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10, py::arg("step") = 5e-5,
        py::arg("max_step") = 0.0, py::arg("max_steps") = 500000, py::arg("jacobian") = "autodiff",
        py::arg("linear_solver") = "dense", py::arg("backlash_events") = false, py::arg("rate_atol") = -1.0,
        "Forward dynamics of the exact (finite-rotation) model model.compliant from its augmented (q0, v0) at t[0] "
        "(small_to_exact_state converts a small-deformation state), output at every t. The controller sees the "
        "small-deformation state (t, x, xd), as in simulate. method: 'cvode' (BDF, dense autodiff Jacobian) or "
        "'rk4'. Returns t, q, v, u (rows per output time), events [(t, joint, 'contact'|'separation')] and stats.");

  // ---- closed kinematic chains: the joint graph, compliant closed-link dynamics, rigid loops ----
  py::class_<ClosedLinkBody>(m, "ClosedLinkBody", "A link of a ClosedLinkModel (read-only copy).")
      .def_property_readonly("name", [](const ClosedLinkBody& b) { return b.name; })
      .def_property_readonly("mass", [](const ClosedLinkBody& b) { return b.mass; })
      .def_property_readonly("inertia", [](const ClosedLinkBody& b) -> Eigen::Matrix3d { return b.inertia; },
                             "3x3 inertia about the centre of mass, link (centre-of-mass) frame")
      .def("__repr__", [](const ClosedLinkBody& b) {
        return "<flexdyn.ClosedLinkBody '" + b.name + "' mass=" + py::repr(py::float_(b.mass)).cast<std::string>() + ">";
      });
  py::class_<ClosedLinkJoint>(m, "ClosedLinkJoint",
      "A joint of a ClosedLinkModel (read-only copy): links ir (nearer the base) and it, its frame on each side "
      "(4x4, in the link's centre-of-mass frame), axis and compliance parameters.")
      .def_property_readonly("name", [](const ClosedLinkJoint& j) { return j.name; })
      .def_property_readonly("ir", [](const ClosedLinkJoint& j) { return j.ir; }, "link on the base side")
      .def_property_readonly("it", [](const ClosedLinkJoint& j) { return j.it; }, "link on the end-effector side")
      .def_property_readonly("frame_ir", [](const ClosedLinkJoint& j) -> Eigen::Matrix4d { return j.frame_ir.homogeneous(); },
                             "joint frame (4x4) in link ir's centre-of-mass frame")
      .def_property_readonly("frame_it", [](const ClosedLinkJoint& j) -> Eigen::Matrix4d { return j.frame_it.homogeneous(); },
                             "joint frame (4x4) in link it's centre-of-mass frame")
      .def_property_readonly("axis", [](const ClosedLinkJoint& j) -> Eigen::Vector3d { return j.axis; })
      .def_property_readonly("params", [](const ClosedLinkJoint& j) { return j.params; }, "a copy of its CompliantJointParams")
      .def_property_readonly("drive", [](const ClosedLinkJoint& j) {
        return std::string(j.params.drive == DriveType::Gear ? "gear" : j.params.drive == DriveType::Direct ? "direct" : "passive");
      })
      .def_property_readonly("active", &ClosedLinkJoint::active, "gear-driven (has a rotor state)")
      .def("__repr__", [](const ClosedLinkJoint& j) {
        return "<flexdyn.ClosedLinkJoint '" + j.name + "' ir=" + std::to_string(j.ir) + " it=" + std::to_string(j.it) + ">";
      });
  py::class_<ClosedLinkFrame>(m, "ClosedLinkFrame", "A named frame on a link of a ClosedLinkModel (read-only copy).")
      .def_property_readonly("name", [](const ClosedLinkFrame& f) { return f.name; })
      .def_property_readonly("link", [](const ClosedLinkFrame& f) { return f.link; })
      .def_property_readonly("placement", [](const ClosedLinkFrame& f) -> Eigen::Matrix4d { return f.placement.homogeneous(); },
                             "4x4 placement in the link's centre-of-mass frame")
      .def("__repr__", [](const ClosedLinkFrame& f) {
        return "<flexdyn.ClosedLinkFrame '" + f.name + "' link=" + std::to_string(f.link) + ">";
      });

  py::class_<ClosedLinkModel>(m, "ClosedLinkModel",
      "A robot whose links and joints form a graph (parallel and closed-link manipulators, seed ch. 9). Link 0 is "
      "the base; every joint joins link ir (nearer the base) and link it, and is a 6-DOF spring-dashpot.")
      .def(py::init<>())
      .def_readwrite("name", &ClosedLinkModel::name)
      .def_property("gravity", [](const ClosedLinkModel& mo) -> Eigen::Vector3d { return mo.gravity; },
          [](ClosedLinkModel& mo, const py::object& x) {
            mo.gravity = sized_vector(x, "gravity", 3, "ClosedLinkModel.gravity");
          }, "gravity acceleration in the world frame (m/s^2), default (0, 0, -9.81)")
      .def_property_readonly("nlinks", &ClosedLinkModel::nlinks, "number of links without the base")
      .def_property_readonly("njoints", &ClosedLinkModel::njoints)
      .def_property_readonly("nframes", [](const ClosedLinkModel& mo) { return static_cast<int>(mo.frames.size()); })
      .def_property_readonly("nrotors", [](const ClosedLinkModel& mo) { return mo.nrotors; }, "gear-driven joints")
      .def_property_readonly("ninputs", [](const ClosedLinkModel& mo) { return mo.ninputs; }, "gear and direct-drive joints")
      .def_property_readonly("links", [](const ClosedLinkModel& mo) { return mo.links; },
                             "ClosedLinkBody of every link, index 0 = the base")
      .def_property_readonly("joints", [](const ClosedLinkModel& mo) { return mo.joints; })
      .def_property_readonly("frames", [](const ClosedLinkModel& mo) { return mo.frames; })
      .def_property_readonly("link_names", [](const ClosedLinkModel& mo) {
        std::vector<std::string> out;
        for (const auto& l : mo.links) out.push_back(l.name);
        return out;
      }, "index 0 = the base")
      .def_property_readonly("joint_names", [](const ClosedLinkModel& mo) {
        std::vector<std::string> out;
        for (const auto& j : mo.joints) out.push_back(j.name);
        return out;
      })
      .def_property_readonly("frame_names", [](const ClosedLinkModel& mo) {
        std::vector<std::string> out;
        for (const auto& f : mo.frames) out.push_back(f.name);
        return out;
      })
      .def_property_readonly("plus", [](const ClosedLinkModel& mo) { return mo.plus; },
                             "+i per link: the joints where link i is the ir side (joint indices)")
      .def_property_readonly("minus", [](const ClosedLinkModel& mo) { return mo.minus; },
                             "-i per link: the joints where link i is the it side (joint indices)")
      .def_property_readonly("rotor", [](const ClosedLinkModel& mo) { return mo.rotor; },
                             "per joint: index of its rotor state (gear drive) or -1")
      .def_property_readonly("input", [](const ClosedLinkModel& mo) { return mo.input; },
                             "per joint: index of its motor input (gear and direct drive) or -1")
      .def("link_index", [](const ClosedLinkModel& mo, const std::string& n) {
            const int i = mo.link_index(n);
            if (i < 0) throw ModelError("no link named '" + n + "'");
            return i;
          }, py::arg("name"))
      .def("joint_index", [](const ClosedLinkModel& mo, const std::string& n) {
            const int j = mo.joint_index(n);
            if (j < 0) throw ModelError("no joint named '" + n + "'");
            return j;
          }, py::arg("name"))
      .def("frame_index", [](const ClosedLinkModel& mo, const std::string& n) {
            const int f = mo.frame_index(n);
            if (f < 0) throw ModelError("no frame named '" + n + "'");
            return f;
          }, py::arg("name"))
      .def("com", [](const ClosedLinkModel& mo, const py::object& link) -> Eigen::Vector3d {
            return mo.com(closed_link_arg(mo, link, "ClosedLinkModel.com"));
          }, py::arg("link"), "centre of mass of a link (name or index) in the frame it was given in (add_link)")
      .def("add_link",
          [](ClosedLinkModel& mo, const std::string& name, double mass, const py::object& com, const py::object& I) {
            const std::string fn = "ClosedLinkModel.add_link";
            const Eigen::Vector3d c = sized_vector(com, "com", 3, fn);
            const MatrixXd In = as_matrix(I, "inertia", fn);
            if (In.rows() != 3 || In.cols() != 3) throw ArgumentError(fn + ": inertia must be 3x3, got " + shape_of(In));
            return mo.add_link(name, mass, c, In);
          },
          py::arg("name"), py::arg("mass"), py::arg("com"), py::arg("inertia"),
          "Adds a link of `mass` with its centre of mass at `com` and 3x3 inertia about it, both in the frame the "
          "joints will be placed in; returns its index (1, 2, ...).")
      .def("add_joint",
          [](ClosedLinkModel& mo, const std::string& name, const py::object& ir, const py::object& it,
             const Eigen::Matrix4d& placement_ir, const Eigen::Matrix4d& placement_it,
             const CompliantJointParams& params, const py::object& axis) {
            const std::string fn = "ClosedLinkModel.add_joint";
            const int a = py::isinstance<py::int_>(ir) ? ir.cast<int>() : closed_link_arg(mo, ir, fn);
            const int b = py::isinstance<py::int_>(it) ? it.cast<int>() : closed_link_arg(mo, it, fn);
            return mo.add_joint(name, a, b, se3_from_matrix(placement_ir, "add_joint (placement_ir)"),
                                se3_from_matrix(placement_it, "add_joint (placement_it)"), params,
                                sized_vector(axis, "axis", 3, fn));
          },
          py::arg("name"), py::arg("ir"), py::arg("it"), py::arg("placement_ir") = Eigen::Matrix4d::Identity(),
          py::arg("placement_it") = Eigen::Matrix4d::Identity(), py::arg("params"),
          py::arg("axis") = Eigen::Vector3d::UnitZ(),
          "Adds a joint between links ir (nearer the base) and it (index or name); the placements (4x4) are in the "
          "frames the links were given in. params: CompliantJointParams (springs, dampers, drive, rotor). Returns "
          "its index.")
      .def("add_frame",
          [](ClosedLinkModel& mo, const std::string& name, const py::object& link, const Eigen::Matrix4d& placement) {
            const int l = py::isinstance<py::int_>(link) ? link.cast<int>()
                                                        : closed_link_arg(mo, link, "ClosedLinkModel.add_frame");
            return mo.add_frame(name, l, se3_from_matrix(placement, "add_frame"));
          },
          py::arg("name"), py::arg("link"), py::arg("placement") = Eigen::Matrix4d::Identity(),
          "Adds a named frame on a link (index or name), placed in the frame the link was given in.")
      .def("validate", &ClosedLinkModel::validate,
           "Raises ModelError naming the first link not connected to the base through the joints.")
      .def("__repr__", [](const ClosedLinkModel& mo) {
        return "<flexdyn.ClosedLinkModel '" + mo.name + "' links=" + std::to_string(mo.nlinks()) +
               " joints=" + std::to_string(mo.njoints()) + " rotors=" + std::to_string(mo.nrotors) + ">";
      });

  m.def("load_closed_link_urdf", [](const py::object& path) {
          return load_closed_link_urdf(py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>());
        }, py::arg("path"),
        "Loads a closed-chain URDF: the tree joints with <flexdyn:compliance>, plus <flexdyn:loop_joint> and "
        "<flexdyn:frame> elements (see the README).");
  m.def("load_closed_link_urdf_string", &load_closed_link_urdf_string, py::arg("xml"),
        py::arg("source_name") = "<string>");

  py::class_<ClosedLinkState>(m, "ClosedLinkState",
      "State of the compliant closed-link model. Per link (index 0, the base, is ignored): centre-of-mass position "
      "r and velocity v (world), orientation R (world) and angular velocity w (link frame); per rotor its angle "
      "theta and rate theta_dot. The list entries are numpy views into the state (x.r[1][2] = 0.5 writes through); "
      "assigning a whole list copies it in.")
      .def(py::init<const ClosedLinkModel&>(), py::arg("model"), "the model at rest: every link at the origin, R = I")
      .def_property("r", [](py::object self) { return link_views(self.cast<ClosedLinkState&>().r, self); },
                    [](ClosedLinkState& x, const py::object& val) { set_link_vectors(x.r, val, "r"); })
      .def_property("v", [](py::object self) { return link_views(self.cast<ClosedLinkState&>().v, self); },
                    [](ClosedLinkState& x, const py::object& val) { set_link_vectors(x.v, val, "v"); })
      .def_property("w", [](py::object self) { return link_views(self.cast<ClosedLinkState&>().w, self); },
                    [](ClosedLinkState& x, const py::object& val) { set_link_vectors(x.w, val, "w"); })
      .def_property("R", [](py::object self) { return link_views(self.cast<ClosedLinkState&>().R, self); },
                    [](ClosedLinkState& x, const py::object& val) { set_link_rotations(x.R, val); })
      .def_property("theta",
          [](py::object self) {
            VectorXd& t = self.cast<ClosedLinkState&>().theta;
            return py::array_t<double>({py::ssize_t(t.size())}, {py::ssize_t(sizeof(double))}, t.data(), self);
          },
          [](ClosedLinkState& x, const py::object& val) {
            x.theta = sized_vector(val, "theta", x.theta.size(), "ClosedLinkState.theta");
          }, "rotor angles (one per gear-driven joint)")
      .def_property("theta_dot",
          [](py::object self) {
            VectorXd& t = self.cast<ClosedLinkState&>().theta_dot;
            return py::array_t<double>({py::ssize_t(t.size())}, {py::ssize_t(sizeof(double))}, t.data(), self);
          },
          [](ClosedLinkState& x, const py::object& val) {
            x.theta_dot = sized_vector(val, "theta_dot", x.theta_dot.size(), "ClosedLinkState.theta_dot");
          }, "rotor rates")
      .def_property_readonly("nlinks", [](const ClosedLinkState& x) { return static_cast<int>(x.r.size()) - 1; })
      .def("copy", [](const ClosedLinkState& x) { return ClosedLinkState(x); })
      .def("__copy__", [](const ClosedLinkState& x) { return ClosedLinkState(x); })
      .def("__deepcopy__", [](const ClosedLinkState& x, const py::object&) { return ClosedLinkState(x); }, py::arg("memo"))
      .def("__repr__", [](const ClosedLinkState& x) {
        return "<flexdyn.ClosedLinkState links=" + std::to_string(x.r.size() - 1) +
               " rotors=" + std::to_string(x.theta.size()) + ">";
      });

  py::class_<ClosedLinkData>(m, "ClosedLinkData",
      "Results of closed_link_dynamics: per link (rows, index 0 = the base) force (world, without gravity), moment "
      "about the centre of mass (link frame), v_dot (world), w_dot (link frame); per joint d, delta (rows), "
      "joint_angle, potential (J), dissipation (W); theta_ddot per rotor.")
      .def(py::init<const ClosedLinkModel&>(), py::arg("model"))
      .def_property_readonly("v_dot", [](const ClosedLinkData& d) { return stack3(d.v_dot); })
      .def_property_readonly("w_dot", [](const ClosedLinkData& d) { return stack3(d.w_dot); })
      .def_property_readonly("force", [](const ClosedLinkData& d) { return stack3(d.force); })
      .def_property_readonly("moment", [](const ClosedLinkData& d) { return stack3(d.moment); })
      .def_property_readonly("d", [](const ClosedLinkData& d) { return stack3(d.d); }, "translational deformation per joint")
      .def_property_readonly("delta", [](const ClosedLinkData& d) { return stack3(d.delta); }, "rotational deformation per joint")
      .def_property_readonly("theta_ddot", [](const ClosedLinkData& d) { return VectorXd(d.theta_ddot); })
      .def_property_readonly("joint_angle", [](const ClosedLinkData& d) { return VectorXd(d.joint_angle); },
                             "theta / N (gear) or the free twist (passive, direct) per joint")
      .def_property_readonly("potential", [](const ClosedLinkData& d) { return VectorXd(d.potential); })
      .def_property_readonly("dissipation", [](const ClosedLinkData& d) { return VectorXd(d.dissipation); })
      .def("as_dict", [](const ClosedLinkData& d) {
        return py::dict(py::arg("v_dot") = stack3(d.v_dot), py::arg("w_dot") = stack3(d.w_dot),
                        py::arg("theta_ddot") = d.theta_ddot, py::arg("force") = stack3(d.force),
                        py::arg("moment") = stack3(d.moment), py::arg("d") = stack3(d.d),
                        py::arg("delta") = stack3(d.delta), py::arg("joint_angle") = d.joint_angle,
                        py::arg("potential") = d.potential, py::arg("dissipation") = d.dissipation);
      });

  m.def("closed_link_dynamics",
        [](const ClosedLinkModel& mo, const ClosedLinkState& x, const py::object& u_, py::object data) {
          const std::string fn = "closed_link_dynamics";
          check_closed_state(mo, x, fn);
          const VectorXd u = u_.is_none() ? VectorXd::Zero(mo.ninputs) : sized_vector(u_, "u", mo.ninputs, fn);
          if (data.is_none()) data = py::cast(ClosedLinkData(mo));
          ClosedLinkData& d = data.cast<ClosedLinkData&>();
          check_closed_data(mo, d, fn);
          closed_link_dynamics<double>(mo, x, u, d);
          return data;
        },
        py::arg("model"), py::arg("state"), py::arg("u") = py::none(), py::arg("data") = py::none(),
        "Link and rotor accelerations of the compliant closed-link model (seed Fig 9.6) under motor inputs u "
        "(size ninputs; None: zero). Fills and returns `data` (a new ClosedLinkData when None).");
  m.def("closed_link_energy",
        [](const ClosedLinkModel& mo, const ClosedLinkState& x, py::object data) {
          const std::string fn = "closed_link_energy";
          check_closed_state(mo, x, fn);
          if (data.is_none()) data = py::cast(ClosedLinkData(mo));
          ClosedLinkData& d = data.cast<ClosedLinkData&>();
          check_closed_data(mo, d, fn);
          return closed_link_energy<double>(mo, x, d);
        },
        py::arg("model"), py::arg("state"), py::arg("data") = py::none(),
        "Kinetic energy of links and rotors plus gravitational and spring potential energy (J).");
  m.def("closed_link_state_size", &closed_link_state_size, py::arg("model"), "13 nlinks + 2 nrotors");
  m.def("pack_closed_link_state",
        [](const ClosedLinkModel& mo, const ClosedLinkState& x) -> VectorXd {
          check_closed_state(mo, x, "pack_closed_link_state");
          return pack_closed_link_state(mo, x);
        },
        py::arg("model"), py::arg("state"),
        "Flat state y = [r_i, quaternion_i (w, x, y, z) for links 1..L; theta; v_i, w_i for links 1..L; theta_dot].");
  m.def("unpack_closed_link_state",
        [](const ClosedLinkModel& mo, const py::object& y) {
          const std::string fn = "unpack_closed_link_state";
          return unpack_closed_link_state(mo, sized_vector(y, "y", closed_link_state_size(mo), fn));
        },
        py::arg("model"), py::arg("y"), "The ClosedLinkState of a flat state (quaternions normalised).");
  m.def("closed_link_frame_placement",
        [](const ClosedLinkModel& mo, const ClosedLinkState& x, const py::object& frame) -> Eigen::Matrix4d {
          const std::string fn = "closed_link_frame_placement";
          check_closed_state(mo, x, fn);
          return closed_link_frame_placement(mo, x, closed_frame_arg(mo, frame, fn)).homogeneous();
        },
        py::arg("model"), py::arg("state"), py::arg("frame"),
        "World placement (4x4) of a frame (name or index into model.frames) at the state.");

  // rigid loops
  py::class_<RigidLoopModel>(m, "RigidLoopModel",
      "The rigid-joint version of a ClosedLinkModel: a spanning tree of revolute joints (`tree`, an ordinary "
      "Model) plus a 5-row loop-closure constraint for every joint left out of the tree. Copies the graph.")
      .def(py::init<const ClosedLinkModel&>(), py::arg("model"))
      .def_property_readonly("graph", [](const RigidLoopModel& r) { return r.graph; }, "a copy of the ClosedLinkModel")
      .def_property_readonly("tree", [](const RigidLoopModel& r) { return r.tree; }, "a copy of the spanning tree")
      .def_property_readonly("loops", [](const RigidLoopModel& r) {
        std::vector<std::string> out;
        for (const auto& l : r.loops) out.push_back(l.name);
        return out;
      }, "names of the graph joints that close loops")
      .def_property_readonly("loop_joints", [](const RigidLoopModel& r) {
        std::vector<int> out;
        for (const auto& l : r.loops) out.push_back(l.graph_joint);
        return out;
      }, "graph joint index of every loop")
      .def_property_readonly("actuated", [](const RigidLoopModel& r) { return r.actuated; },
                             "tree dofs of the gear and direct-drive joints, in graph order")
      .def_property_readonly("passive", [](const RigidLoopModel& r) { return r.passive; }, "the other tree dofs")
      .def_property_readonly("tree_joint", [](const RigidLoopModel& r) { return r.tree_joint; },
                             "per graph joint: its tree joint, or -1 when it closes a loop")
      .def_property_readonly("link_joint", [](const RigidLoopModel& r) { return r.link_joint; },
                             "per graph link: the tree joint that carries it (0: the base)")
      .def_property_readonly("com_frame", [](const RigidLoopModel& r) { return r.com_frame; },
                             "per graph link: the tree frame at its centre of mass")
      .def_property_readonly("frame", [](const RigidLoopModel& r) { return r.frame; },
                             "per graph frame (graph.frames): its tree frame")
      .def_property_readonly("nq", [](const RigidLoopModel& r) { return r.tree.nq; })
      .def_property_readonly("nv", &RigidLoopModel::nv)
      .def_property_readonly("nc", &RigidLoopModel::nc, "constraint rows (5 per loop)")
      .def("dof", [](const RigidLoopModel& r, const py::object& joint) {
            return r.dof(closed_joint_arg(r.graph, joint, "RigidLoopModel.dof"));
          }, py::arg("joint"), "tree dof of a graph joint (index or name); -1 for a loop joint")
      .def("create_data", [](const RigidLoopModel& r) { return LoopData(r); })
      .def("__repr__", [](const RigidLoopModel& r) {
        return "<flexdyn.RigidLoopModel '" + r.tree.name + "' nv=" + std::to_string(r.nv()) +
               " loops=" + std::to_string(r.loops.size()) + " nc=" + std::to_string(r.nc()) + ">";
      });
  py::class_<LoopData>(m, "LoopData", "Work space of the loop-closure algorithms for one RigidLoopModel.")
      .def(py::init<const RigidLoopModel&>(), py::arg("model"), py::keep_alive<1, 2>())
      .def_property_readonly("J", [](const LoopData& d) { return MatrixXd(d.J); },
                             "the constraint Jacobian of the last loop_jacobian")
      .def_property_readonly("tree", [](const LoopData& d) { return d.tree; }, "a copy of the tree's Data");

  py::class_<AssemblyResult>(m, "AssemblyResult")
      .def_property_readonly("q", [](const AssemblyResult& r) { return VectorXd(r.q); })
      .def_readonly("iterations", &AssemblyResult::iterations)
      .def_readonly("residual", &AssemblyResult::residual, "max |phi| at q")
      .def("__repr__", [](const AssemblyResult& r) {
        return "<flexdyn.AssemblyResult iterations=" + std::to_string(r.iterations) +
               " residual=" + py::repr(py::float_(r.residual)).cast<std::string>() + ">";
      });
  py::class_<ConstrainedDynamics>(m, "ConstrainedDynamics")
      .def_property_readonly("a", [](const ConstrainedDynamics& r) { return VectorXd(r.a); }, "tree accelerations")
      .def_property_readonly("lambda_", [](const ConstrainedDynamics& r) { return VectorXd(r.lambda); },
                             "constraint forces (nc; minimum norm where rows are redundant); also getattr(r, 'lambda')")
      .def_property_readonly("lambda", [](const ConstrainedDynamics& r) { return VectorXd(r.lambda); })
      .def_readonly("rank", &ConstrainedDynamics::rank, "rank of the constraint Jacobian");
  py::class_<ParallelInverseDynamics>(m, "ParallelInverseDynamics")
      .def_property_readonly("q", [](const ParallelInverseDynamics& r) { return VectorXd(r.q); })
      .def_property_readonly("v", [](const ParallelInverseDynamics& r) { return VectorXd(r.v); })
      .def_property_readonly("a", [](const ParallelInverseDynamics& r) { return VectorXd(r.a); })
      .def_property_readonly("u", [](const ParallelInverseDynamics& r) { return VectorXd(r.u); },
                             "actuator torques, one per actuated joint (graph order)")
      .def_property_readonly("lambda_", [](const ParallelInverseDynamics& r) { return VectorXd(r.lambda); },
                             "constraint forces; also getattr(r, 'lambda')")
      .def_property_readonly("lambda", [](const ParallelInverseDynamics& r) { return VectorXd(r.lambda); });

#define FLEXDYN_LOOP_OPTION_ARGS \
  py::arg("tolerance") = 1e-12, py::arg("max_iterations") = 100, py::arg("rank_tolerance") = 1e-9
  m.def("loop_residual",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_) {
          const std::string fn = "loop_residual";
          check_loop_data(mo, d, fn);
          return loop_residual(mo, d, sized_vector(q_, "q", mo.tree.nq, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"),
        "phi(q): 5 rows per loop, [p_b - p_a; (R_a u1).(R_b a); (R_a u2).(R_b a)].");
  m.def("loop_jacobian",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_) -> MatrixXd {
          const std::string fn = "loop_jacobian";
          check_loop_data(mo, d, fn);
          return loop_jacobian(mo, d, sized_vector(q_, "q", mo.tree.nq, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), "The constraint Jacobian dphi/dq (nc x nv).");
  m.def("loop_bias_acceleration",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& v_) {
          const std::string fn = "loop_bias_acceleration";
          check_loop_data(mo, d, fn);
          return loop_bias_acceleration(mo, d, sized_vector(q_, "q", mo.tree.nq, fn), sized_vector(v_, "v", mo.nv(), fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"),
        "J_dot(q, v) v: on the constraint manifold J a = -J_dot v.");
  m.def("assemble",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_, double tol, int it, double rtol) {
          const std::string fn = "assemble";
          check_loop_data(mo, d, fn);
          return assemble(mo, d, sized_vector(q_, "q_guess", mo.tree.nq, fn), loop_options(tol, it, rtol, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q_guess"), FLEXDYN_LOOP_OPTION_ARGS,
        "Solves phi(q) = 0 for the passive coordinates with the actuated ones held at q_guess's values (the guess "
        "selects the branch). Raises LoopClosureError naming the loop when it cannot close.");
  m.def("assemble_velocity",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& va_, double tol, int it,
           double rtol) {
          const std::string fn = "assemble_velocity";
          check_loop_data(mo, d, fn);
          return assemble_velocity(mo, d, sized_vector(q_, "q", mo.tree.nq, fn),
                                   sized_vector(va_, "v_actuated", static_cast<Eigen::Index>(mo.actuated.size()), fn),
                                   loop_options(tol, it, rtol, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v_actuated"), FLEXDYN_LOOP_OPTION_ARGS,
        "v with v[actuated] = v_actuated and J v = 0.");
  m.def("assemble_acceleration",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& v_, const py::object& aa_,
           double tol, int it, double rtol) {
          const std::string fn = "assemble_acceleration";
          check_loop_data(mo, d, fn);
          return assemble_acceleration(mo, d, sized_vector(q_, "q", mo.tree.nq, fn), sized_vector(v_, "v", mo.nv(), fn),
                                       sized_vector(aa_, "a_actuated", static_cast<Eigen::Index>(mo.actuated.size()), fn),
                                       loop_options(tol, it, rtol, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("a_actuated"), FLEXDYN_LOOP_OPTION_ARGS,
        "a with a[actuated] = a_actuated and J a = -J_dot v.");
  m.def("constrained_forward_dynamics",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& v_, const py::object& tau_,
           double alpha, double beta, double tol, int it, double rtol) {
          const std::string fn = "constrained_forward_dynamics";
          check_loop_data(mo, d, fn);
          if (!std::isfinite(alpha) || !std::isfinite(beta))
            throw ArgumentError(fn + ": baumgarte_alpha and baumgarte_beta must be finite");
          return constrained_forward_dynamics(mo, d, sized_vector(q_, "q", mo.tree.nq, fn),
                                              sized_vector(v_, "v", mo.nv(), fn), sized_vector(tau_, "tau", mo.nv(), fn),
                                              alpha, beta, loop_options(tol, it, rtol, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("baumgarte_alpha") = 0.0,
        py::arg("baumgarte_beta") = 0.0, FLEXDYN_LOOP_OPTION_ARGS,
        "M a + h = tau + J^T lambda with J a = -J_dot v - 2 alpha J v - beta^2 phi; redundant rows handled by a "
        "rank-revealing solve. Returns a, lambda_ (minimum norm), rank.");
  m.def("parallel_inverse_dynamics",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& qg_, const py::object& qa_, const py::object& va_,
           const py::object& aa_, double tol, int it, double rtol) {
          const std::string fn = "parallel_inverse_dynamics";
          check_loop_data(mo, d, fn);
          const auto na = static_cast<Eigen::Index>(mo.actuated.size());
          return parallel_inverse_dynamics(mo, d, sized_vector(qg_, "q_guess", mo.tree.nq, fn),
                                           sized_vector(qa_, "q_a", na, fn), sized_vector(va_, "v_a", na, fn),
                                           sized_vector(aa_, "a_a", na, fn), loop_options(tol, it, rtol, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q_guess"), py::arg("q_a"), py::arg("v_a"), py::arg("a_a"),
        FLEXDYN_LOOP_OPTION_ARGS,
        "The actuated joints follow (q_a, v_a, a_a), the passive ones are assembled from q_guess's branch; returns "
        "the assembled q, v, a, the actuator torques u and the constraint forces lambda_.");
  m.def("project_to_constraints",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& v_, double tol, int it,
           double rtol) {
          const std::string fn = "project_to_constraints";
          check_loop_data(mo, d, fn);
          VectorXd q = sized_vector(q_, "q", mo.tree.nq, fn), v = sized_vector(v_, "v", mo.nv(), fn);
          const int iterations = project_to_constraints(mo, d, q, v, loop_options(tol, it, rtol, fn));
          return py::make_tuple(q, v, iterations);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), FLEXDYN_LOOP_OPTION_ARGS,
        "(q, v, iterations): q projected onto phi = 0 and v onto J v = 0 in the kinetic-energy metric.");
#undef FLEXDYN_LOOP_OPTION_ARGS
  m.def("loop_energy",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& v_) {
          const std::string fn = "loop_energy";
          check_loop_data(mo, d, fn);
          return loop_energy(mo, d, sized_vector(q_, "q", mo.tree.nq, fn), sized_vector(v_, "v", mo.nv(), fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"),
        "Kinetic plus gravitational potential energy of the rigid mechanism (J).");
  m.def("undeformed_closed_link_state",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& v_) {
          const std::string fn = "undeformed_closed_link_state";
          check_loop_data(mo, d, fn);
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv()) : sized_vector(v_, "v", mo.nv(), fn);
          return undeformed_closed_link_state(mo, d, sized_vector(q_, "q", mo.tree.nq, fn), v);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(),
        "State of the compliant model (model.graph) with every joint undeformed at tree configuration q, link "
        "velocities from v (None: at rest), rotor angles N q.");

  // closed-chain simulation
  py::class_<ClosedLinkController, std::shared_ptr<ClosedLinkController>>(m, "ClosedLinkController",
      "Motor inputs of the compliant closed-link model. simulate() also takes a Python callable f(t, state) -> u.");
  py::class_<ClosedLinkPDController, ClosedLinkController, std::shared_ptr<ClosedLinkPDController>>(
      m, "ClosedLinkPDController",
      "The seed's per-joint PD law on the rotors: u_j = kp (N q_d - theta) - kv theta_dot [+ kv N q_d_dot with "
      "velocity feed-forward]; q_d from `desired` (one joint-side angle per input); gains from the joints' "
      "CompliantJointParams, adjustable (kp, kv).")
      .def(py::init<const ClosedLinkModel&, std::shared_ptr<const Trajectory>, bool>(), py::arg("model"),
           py::arg("desired"), py::arg("velocity_feedforward") = false, py::keep_alive<1, 2>())
      .def_property("kp", [](const ClosedLinkPDController& c) { return VectorXd(c.kp); },
          [](ClosedLinkPDController& c, const py::object& x) {
            c.kp = sized_vector(x, "kp", c.kp.size(), "ClosedLinkPDController.kp");
          }, "per input")
      .def_property("kv", [](const ClosedLinkPDController& c) { return VectorXd(c.kv); },
          [](ClosedLinkPDController& c, const py::object& x) {
            c.kv = sized_vector(x, "kv", c.kv.size(), "ClosedLinkPDController.kv");
          }, "per input");

  py::class_<ClosedLinkSimulationResult>(m, "ClosedLinkSimulationResult",
      "t, y (one packed state per output time, pack_closed_link_state), u (inputs), joint_angle (per joint) and "
      "stats; r['y'] works too.")
      .def_property_readonly("t", [](const ClosedLinkSimulationResult& r) { return VectorXd(r.t); })
      .def_property_readonly("y", [](const ClosedLinkSimulationResult& r) { return MatrixXd(r.y); })
      .def_property_readonly("u", [](const ClosedLinkSimulationResult& r) { return MatrixXd(r.u); })
      .def_property_readonly("joint_angle", [](const ClosedLinkSimulationResult& r) { return MatrixXd(r.joint_angle); })
      .def_property_readonly("stats", [sim_stats](const ClosedLinkSimulationResult& r) { return sim_stats(r.stats); })
      .def("__getitem__", [](const py::object& self, const std::string& key) {
        if (key != "t" && key != "y" && key != "u" && key != "joint_angle" && key != "stats")
          throw py::key_error(key);
        return self.attr(key.c_str());
      });
  py::class_<RigidLoopSimulationResult>(m, "RigidLoopSimulationResult",
      "t, q, v (rows per output time), constraint_error (max |phi| per output time) and stats; r['q'] works too.")
      .def_property_readonly("t", [](const RigidLoopSimulationResult& r) { return VectorXd(r.t); })
      .def_property_readonly("q", [](const RigidLoopSimulationResult& r) { return MatrixXd(r.q); })
      .def_property_readonly("v", [](const RigidLoopSimulationResult& r) { return MatrixXd(r.v); })
      .def_property_readonly("constraint_error", [](const RigidLoopSimulationResult& r) { return VectorXd(r.constraint_error); })
      .def_property_readonly("stats", [sim_stats](const RigidLoopSimulationResult& r) { return sim_stats(r.stats); })
      .def("__getitem__", [](const py::object& self, const std::string& key) {
        if (key != "t" && key != "q" && key != "v" && key != "constraint_error" && key != "stats")
          throw py::key_error(key);
        return self.attr(key.c_str());
      });

  m.def("simulate",
        [sim_options](const ClosedLinkModel& mo, const py::object& x0_, const py::object& t, const py::object& controller,
                      const std::string& method, double rtol, double atol, double step, double max_step, long max_steps,
                      const std::string& jacobian, const std::string& solver, bool events, double rate_atol) {
          const std::string fn = "simulate";
          if (events) throw ArgumentError("simulate: backlash_events are not supported for closed-link models");
          const SimulationOptions o =
              sim_options(method, rtol, atol, step, max_step, max_steps, jacobian, solver, false, rate_atol);
          ClosedLinkState x0;
          if (py::isinstance<ClosedLinkState>(x0_)) x0 = x0_.cast<ClosedLinkState>();
          else x0 = unpack_closed_link_state(mo, sized_vector(x0_, "x0", closed_link_state_size(mo), fn));
          check_closed_state(mo, x0, fn);
          const VectorXd tt = as_vector(t, "t", fn);
          ClosedLinkSimulationResult r;
          if (controller.is_none()) {
            py::gil_scoped_release release;
            r = simulate(mo, x0, tt, nullptr, o);
          } else if (py::isinstance<ClosedLinkController>(controller)) {
            std::shared_ptr<ClosedLinkController> c = controller.cast<std::shared_ptr<ClosedLinkController>>();
            if (const auto* pd = dynamic_cast<const ClosedLinkPDController*>(c.get()))
              if (pd->kp.size() != mo.ninputs || pd->kv.size() != mo.ninputs)
                throw ArgumentError("simulate: the ClosedLinkPDController was made for a model with " +
                                    std::to_string(pd->kp.size()) + " inputs, this model has " +
                                    std::to_string(mo.ninputs));
            py::gil_scoped_release release;
            r = simulate(mo, x0, tt, c.get(), o);
          } else {
            if (!PyCallable_Check(controller.ptr()))
              throw ArgumentError("simulate: controller must be None, a flexdyn ClosedLinkController or a callable "
                                  "f(t, state) -> u");
            const int n = mo.ninputs;
            ClosedLinkCallbackController cb([controller, n](double time, const ClosedLinkState& x, VectorXd& u) {
              u = as_vector(controller(time, x), "u returned by the controller", "simulate");
              if (u.size() != n)
                throw ArgumentError("simulate: the controller returned " + std::to_string(u.size()) +
                                    " inputs, expected " + std::to_string(n));
            });
            r = simulate(mo, x0, tt, &cb, o);
          }
          return r;
        },
        py::arg("model"), py::arg("x0"), py::arg("t"), py::arg("controller") = py::none(),
        py::arg("method") = "cvode", py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10, py::arg("step") = 5e-5,
        py::arg("max_step") = 0.0, py::arg("max_steps") = 500000, py::arg("jacobian") = "autodiff",
        py::arg("linear_solver") = "reduced_band", py::arg("backlash_events") = false, py::arg("rate_atol") = -1.0,
        "Forward dynamics of the compliant closed-link model from x0 (a ClosedLinkState or a packed vector) at "
        "t[0], output at every t. controller: None (u = 0), a ClosedLinkPDController or a callable f(t, state) -> u "
        "(size ninputs). Returns a ClosedLinkSimulationResult (t, y, u, joint_angle, stats).");
  m.def("simulate_rigid_loop",
        [sim_options](const RigidLoopModel& mo, const py::object& q0_, const py::object& v0_, const py::object& t,
                      const py::object& tau, const std::string& method, double rtol, double atol, double step,
                      double max_step, long max_steps, const std::string& jacobian, const std::string& solver,
                      double rate_atol, bool project, double alpha, double beta, double tol, int it, double rank_tol) {
          const std::string fn = "simulate_rigid_loop";
          const SimulationOptions o =
              sim_options(method, rtol, atol, step, max_step, max_steps, jacobian, solver, false, rate_atol);
          RigidLoopSimulationOptions lo;
          lo.project = project;
          if (!std::isfinite(alpha) || !std::isfinite(beta))
            throw ArgumentError(fn + ": baumgarte_alpha and baumgarte_beta must be finite");
          lo.baumgarte_alpha = alpha;
          lo.baumgarte_beta = beta;
          lo.loop = loop_options(tol, it, rank_tol, fn);
          const VectorXd q0 = sized_vector(q0_, "q0", mo.tree.nq, fn), v0 = sized_vector(v0_, "v0", mo.nv(), fn);
          const VectorXd tt = as_vector(t, "t", fn);
          RigidLoopSimulationResult r;
          if (tau.is_none()) {
            py::gil_scoped_release release;
            r = simulate_rigid_loop(mo, q0, v0, tt, nullptr, o, lo);
          } else if (!PyCallable_Check(tau.ptr())) {
            const VectorXd tau_c = sized_vector(tau, "tau", mo.nv(), fn);  // constant generalized forces
            const LoopTorqueFunction f = [tau_c](double, const VectorXd&, const VectorXd&, VectorXd& out) { out = tau_c; };
            py::gil_scoped_release release;
            r = simulate_rigid_loop(mo, q0, v0, tt, f, o, lo);
          } else {
            const int n = mo.nv();
            const LoopTorqueFunction f = [tau, n](double time, const VectorXd& q, const VectorXd& v, VectorXd& out) {
              out = as_vector(tau(time, q, v), "tau returned by the torque function", "simulate_rigid_loop");
              if (out.size() != n)
                throw ArgumentError("simulate_rigid_loop: the torque function returned " + std::to_string(out.size()) +
                                    " values, expected " + std::to_string(n));
            };
            r = simulate_rigid_loop(mo, q0, v0, tt, f, o, lo);
          }
          return r;
        },
        py::arg("model"), py::arg("q0"), py::arg("v0"), py::arg("t"), py::arg("tau") = py::none(),
        py::arg("method") = "cvode", py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10, py::arg("step") = 5e-5,
        py::arg("max_step") = 0.0, py::arg("max_steps") = 500000, py::arg("jacobian") = "autodiff",
        py::arg("linear_solver") = "reduced_band", py::arg("rate_atol") = -1.0, py::arg("project") = true,
        py::arg("baumgarte_alpha") = 0.0, py::arg("baumgarte_beta") = 0.0, py::arg("tolerance") = 1e-12,
        py::arg("max_iterations") = 100, py::arg("rank_tolerance") = 1e-9,
        "Forward dynamics of the rigid closed mechanism from an assembled (q0, v0). tau: None, constant generalized "
        "forces (size nv) or a callable tau(t, q, v) -> tau. With project (default) q and v are projected onto the "
        "constraints after every step; Baumgarte terms optional. Returns a RigidLoopSimulationResult.");

  // ---- Jacobian performance measures ----------------------------------------------------------
  auto to_task = [](const py::object& task, double L) {
    if (py::isinstance<py::str>(task)) return Task(task_space_from_string(task.cast<std::string>()), L);
    try {
      return Task(task.cast<std::vector<int>>(), L);
    } catch (const py::cast_error&) {
      throw ArgumentError("task must be 'translational', 'rotational', 'full' or a list of rows of [vx vy vz wx wy wz]");
    }
  };
  auto ellipsoid_dict = [](const Ellipsoid& e) {
    return py::dict(py::arg("axes") = e.axes, py::arg("directions") = e.directions, py::arg("center") = e.center,
                    py::arg("rank") = e.rank);
  };
  auto dynamic_dict = [ellipsoid_dict](const DynamicManipulability& r) {  // serial and parallel arms
    py::dict out = ellipsoid_dict(r.ellipsoid);
    out["measure"] = r.measure;
    out["JMinv"] = r.JMinv;
    return out;
  };
  m.def("manipulability",
        [](const py::object& J, const std::string& kind, double tol) {
          return manipulability(as_matrix(J, "J", "manipulability"), manipulability_kind_from_string(kind), tol);
        },
        py::arg("J"), py::arg("kind") = "yoshikawa", py::arg("rank_tol") = 1e-10,
        "Kinematic measure of a task Jacobian J (m x n): 'yoshikawa' sqrt(det(J J^T)), 'inverse_condition' "
        "s_min/s_max, 'condition' s_max/s_min (inf at singularities), 'min_singular', 'harmonic_mean' "
        "sqrt(m / sum s_i^-2). Finite (0) at singular configurations.");
  m.def("manipulability_ellipsoid",
        [ellipsoid_dict](const py::object& J, double tol) {
          return ellipsoid_dict(manipulability_ellipsoid(as_matrix(J, "J", "manipulability_ellipsoid"), tol));
        },
        py::arg("J"), py::arg("rank_tol") = 1e-10, "Semi-axes (singular values), directions (U), rank.");
  m.def("task_jacobian",
        [to_task](const Model& mo, Data& d, const py::object& q, const py::object& frame, const py::object& task,
                  double L) -> MatrixXd {
          check_data(mo, d, "task_jacobian");
          return task_jacobian(mo, d, as_configuration(mo, q, "task_jacobian"), frame_index(mo, frame), to_task(task, L));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("frame"), py::arg("task") = "translational",
        py::arg("length_scale") = 1.0,
        "Frame Jacobian in world-aligned axes, rows of the task: 'translational', 'rotational', 'full' (angular rows "
        "x length_scale) or a list of rows of [vx vy vz wx wy wz].");
  m.def("dynamic_manipulability",
        [to_task, dynamic_dict](const Model& mo, Data& d, const py::object& q_, const py::object& v_,
                                  const py::object& frame, const py::object& task, double L) {
          check_data(mo, d, "dynamic_manipulability");
          const VectorXd q = as_configuration(mo, q_, "dynamic_manipulability");
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv) : as_vector(v_, "v", "dynamic_manipulability");
          const DynamicManipulability r = dynamic_manipulability(mo, d, q, v, frame_index(mo, frame), to_task(task, L));
          return dynamic_dict(r);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(), py::arg("frame") = "tool",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "Yoshikawa's dynamic manipulability: measure sqrt(det(J M^-1 M^-T J^T)), the ellipsoid of task accelerations "
        "for |tau| <= 1 (axes, directions) and its centre b = J_dot v - J M^-1 h (velocity and gravity terms).");
  m.def("manipulability_gradient",
        [to_task](const Model& mo, const py::object& q, const py::object& frame, const std::string& kind,
                  const py::object& task, double L) -> VectorXd {
          return manipulability_gradient(mo, as_vector(q, "q", "manipulability_gradient"), frame_index(mo, frame),
                                         manipulability_kind_from_string(kind), to_task(task, L));
        },
        py::arg("model"), py::arg("q"), py::arg("frame"), py::arg("kind") = "yoshikawa",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "d measure / dq by autodiff of the Jacobian and first-order singular-value perturbation.");
  m.def("stochastic_singularity_measure",
        [](const py::object& J_, const py::object& density, double tol, double rank_tol, double damping) {
          const MatrixXd J = as_matrix(J_, "J", "stochastic_singularity_measure");
          const int mrows = static_cast<int>(J.rows());
          MatrixXd Sigma;
          double err = 0;
          if (density.is_none()) {
            // uniform: Sigma = I / m, closed form
          } else if (py::isinstance<py::tuple>(density) && py::len(density) == 3 &&
                     py::str(density[py::int_(0)]).cast<std::string>() == "deviation") {
            const double g = density[py::int_(1)].cast<double>();
            const VectorXd e = as_vector(density[py::int_(2)], "direction", "stochastic_singularity_measure");
            if (e.size() != mrows)
              throw ArgumentError("stochastic_singularity_measure: the deviation direction has " +
                                  std::to_string(e.size()) + " entries, the task " + std::to_string(mrows));
            Sigma = deviation_second_moment(e, g, tol, &err);
          } else if (PyCallable_Check(density.ptr())) {
            Sigma = direction_second_moment(mrows, [&](const Eigen::VectorXd& x) {
              return density(x).cast<double>();
            }, tol, &err);
          } else {
            throw ArgumentError("stochastic_singularity_measure: density must be None (uniform), a callable p(x) on "
                                "the unit sphere, or ('deviation', g, direction)");
          }
          return stochastic_singularity_measure(J, Sigma, rank_tol, damping);
        },
        py::arg("J"), py::arg("density") = py::none(), py::arg("tol") = 1e-6, py::arg("rank_tol") = 1e-10,
        py::arg("damping") = 0.0,
        "E_s = E[x^T (I - J J^+) x] for unit task directions x with the given density: None = uniform, exactly "
        "(m - r)/m; a callable p(x) (need not be normalised) or ('deviation', g, direction), integrated over the "
        "task sphere (m = 2 or 3) to relative tolerance tol. damping > 0: the damped least-squares inverse.");
  auto density_fn = [](const py::object& density) -> std::function<double(const Eigen::VectorXd&)> {
    if (density.is_none()) return nullptr;
    if (!PyCallable_Check(density.ptr()))
      throw ArgumentError("density must be None (uniform) or a callable p(x) on the unit task sphere");
    return [density](const Eigen::VectorXd& x) { return density(x).cast<double>(); };
  };
  m.def("stochastic_manipulability",
        [density_fn](const py::object& J, const py::object& density, double tol, double rank_tol) {
          return stochastic_manipulability(as_matrix(J, "J", "stochastic_manipulability"), density_fn(density), tol,
                                           rank_tol);
        },
        py::arg("J"), py::arg("density") = py::none(), py::arg("tol") = 1e-6, py::arg("rank_tol") = 1e-10,
        "E[r(x)]: the expected radius of the manipulability ellipsoid along a random unit task direction x "
        "(uniform, or the callable density p(x)); m = 2 or 3.");
  m.def("stochastic_dynamic_manipulability",
        [to_task, density_fn](const Model& mo, Data& d, const py::object& q_, const py::object& v_,
                              const py::object& frame, const py::object& task, double L, const py::object& density,
                              double tol) {
          check_data(mo, d, "stochastic_dynamic_manipulability");
          const VectorXd q = as_configuration(mo, q_, "stochastic_dynamic_manipulability");
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv) : as_vector(v_, "v", "stochastic_dynamic_manipulability");
          const DynamicManipulability r = dynamic_manipulability(mo, d, q, v, frame_index(mo, frame), to_task(task, L));
          return stochastic_dynamic_manipulability(r, density_fn(density), tol);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(), py::arg("frame") = "tool",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0, py::arg("density") = py::none(),
        py::arg("tol") = 1e-6,
        "E[t(x)]: the expected largest task acceleration along a random unit direction that unit torques reach "
        "from the dynamic ellipsoid shifted by the velocity and gravity terms.");
  m.def("measure_gradient",
        [to_task, density_fn](const Model& mo, const py::object& q_, const py::object& frame, const std::string& measure,
                              const py::object& task, double L, const py::object& v_, const py::object& density,
                              double damping, double tol) -> VectorXd {
          const char* fn = "measure_gradient";
          const VectorXd q = as_vector(q_, "q", fn);
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv) : as_vector(v_, "v", fn);
          const int f = frame_index(mo, frame);
          const Task t = to_task(task, L);
          if (measure == "dynamic") return dynamic_manipulability_gradient(mo, q, v, f, t);
          if (measure == "stochastic_singularity") {
            MatrixXd Sigma;
            if (!density.is_none()) {
              Data d(mo);
              const auto rows = task_jacobian(mo, d, q, f, t).rows();
              Sigma = direction_second_moment(static_cast<int>(rows), density_fn(density), tol);
            }
            return stochastic_singularity_measure_gradient(mo, q, f, t, Sigma, damping);
          }
          if (measure == "stochastic") return stochastic_manipulability_gradient(mo, q, f, t, density_fn(density), tol);
          if (measure == "stochastic_dynamic")
            return stochastic_dynamic_manipulability_gradient(mo, q, v, f, t, density_fn(density), tol);
          return manipulability_gradient(mo, q, f, manipulability_kind_from_string(measure), t);
        },
        py::arg("model"), py::arg("q"), py::arg("frame"), py::arg("measure") = "yoshikawa",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0, py::arg("v") = py::none(),
        py::arg("density") = py::none(), py::arg("damping") = 0.0, py::arg("tol") = 1e-6,
        "d measure / dq by forward-mode autodiff: a kinematic kind ('yoshikawa', 'inverse_condition', "
        "'min_singular', 'harmonic_mean', 'condition'), 'dynamic' (Yoshikawa's dynamic measure at v), "
        "'stochastic_singularity' (E_s, with damping > 0; 0 without), 'stochastic' (stochastic manipulability) or "
        "'stochastic_dynamic', with the direction density None (uniform) or a callable p(x).");
  // ---- parallel-driven (closed-loop) mechanisms ----
  // frame: a name of the graph's frames (flexdyn:frame) or of the tree's frames, or a tree frame index
  auto loop_frame = [](const RigidLoopModel& mo, const py::object& frame) {
    if (py::isinstance<py::str>(frame)) {
      const std::string n = frame.cast<std::string>();
      const int g = mo.graph.frame_index(n);
      if (g >= 0) return mo.frame[static_cast<std::size_t>(g)];
    }
    return frame_index(mo.tree, frame);
  };
  m.def("loop_velocity_map",
        [](const RigidLoopModel& mo, LoopData& d, const py::object& q_) -> MatrixXd {
          check_loop_data(mo, d, "loop_velocity_map");
          return loop_velocity_map(mo, d, sized_vector(q_, "q", mo.tree.nq, "loop_velocity_map"));
        },
        py::arg("model"), py::arg("data"), py::arg("q"),
        "G = dq/dq_a (nv x na) at an assembled q: tree rates per unit rate of each actuated joint.");
  m.def("parallel_task_jacobian",
        [to_task, loop_frame](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& frame,
                              const py::object& task, double L) -> MatrixXd {
          check_loop_data(mo, d, "parallel_task_jacobian");
          return parallel_task_jacobian(mo, d, sized_vector(q_, "q", mo.tree.nq, "parallel_task_jacobian"),
                                        loop_frame(mo, frame), to_task(task, L));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("frame") = "end_effector",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "Task Jacobian in the motors' coordinates, J_a = J G, of a closed mechanism at an assembled q.");
  m.def("parallel_dynamic_manipulability",
        [to_task, loop_frame, dynamic_dict](const RigidLoopModel& mo, LoopData& d, const py::object& q_,
                                              const py::object& v_, const py::object& frame, const py::object& task,
                                              double L) {
          const std::string fn = "parallel_dynamic_manipulability";
          check_loop_data(mo, d, fn);
          const VectorXd q = sized_vector(q_, "q", mo.tree.nq, fn);
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv()) : sized_vector(v_, "v", mo.nv(), fn);
          const DynamicManipulability r = parallel_dynamic_manipulability(mo, d, q, v, loop_frame(mo, frame), to_task(task, L));
          return dynamic_dict(r);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(), py::arg("frame") = "end_effector",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "Dynamic manipulability with the actuator dynamics of the closed mechanism (M_a = G^T M G): measure, "
        "ellipsoid of task accelerations for |u| <= 1 and its centre (velocity and gravity terms).");
  m.def("parallel_manipulability_gradient",
        [to_task, loop_frame](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& frame,
                              const std::string& kind, const py::object& task, double L) -> VectorXd {
          check_loop_data(mo, d, "parallel_manipulability_gradient");
          return parallel_manipulability_gradient(mo, d, sized_vector(q_, "q", mo.tree.nq, "parallel_manipulability_gradient"),
                                                  loop_frame(mo, frame), manipulability_kind_from_string(kind),
                                                  to_task(task, L));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("frame") = "end_effector", py::arg("kind") = "yoshikawa",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "d measure / dq_a of a kinematic measure of J_a, by autodiff along the loop-consistent motion G e_k.");
  m.def("optimize_redundant_configuration",
        [to_task, loop_frame](const RigidLoopModel& mo, LoopData& d, const py::object& q_, const py::object& frame,
                              const py::object& task, double L, const std::string& kind, bool dynamic, int iters,
                              double tol, double step) {
          const std::string fn = "optimize_redundant_configuration";
          check_loop_data(mo, d, fn);
          RedundancyOptions o;
          o.kind = manipulability_kind_from_string(kind);
          o.dynamic = dynamic;
          o.max_iterations = iters;
          o.tolerance = tol;
          o.initial_step = step;
          const RedundancyOptimum r = optimize_redundant_configuration(mo, d, sized_vector(q_, "q0", mo.tree.nq, fn),
                                                                       loop_frame(mo, frame), to_task(task, L), o);
          return py::dict(py::arg("q") = r.q, py::arg("measure") = r.measure,
                          py::arg("initial_measure") = r.initial_measure, py::arg("iterations") = r.iterations,
                          py::arg("projected_gradient") = r.projected_gradient, py::arg("history") = r.history);
        },
        py::arg("model"), py::arg("data"), py::arg("q0"), py::arg("frame") = "end_effector",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0, py::arg("kind") = "yoshikawa",
        py::arg("dynamic") = false, py::arg("max_iterations") = 200, py::arg("tolerance") = 1e-8,
        py::arg("initial_step") = 0.1,
        "Maximizes a measure over the self-motion of a redundant mechanism from the assembled q0, keeping the "
        "frame's task position; returns q, measure, initial_measure, iterations, projected_gradient, history.");
  m.def("direction_expectation",
        [density_fn](int mdim, const py::function& f, const py::object& density, double tol) {
          double err = 0;
          const double e = direction_expectation(mdim, density_fn(density), [&](const Eigen::VectorXd& x) {
            return f(x).cast<double>();
          }, tol, &err);
          return py::make_tuple(e, err);
        },
        py::arg("m"), py::arg("f"), py::arg("density") = py::none(), py::arg("tol") = 1e-6,
        "E_P[f(x)] over unit directions x of R^m (m = 2 or 3), uniform or density p(x); returns (value, error "
        "estimate) of the adaptive quadrature.");
  m.def("direction_second_moment",
        [](int mdim, const py::function& density, double tol) {
          double err = 0;
          const MatrixXd S = direction_second_moment(mdim, [&](const Eigen::VectorXd& x) {
            return density(x).cast<double>();
          }, tol, &err);
          return py::make_tuple(S, err);
        },
        py::arg("m"), py::arg("density"), py::arg("tol") = 1e-6,
        "(Sigma = E[x x^T], error estimate) of a direction density on the unit sphere of R^m (m = 2, 3).");

  m.def("load_compliant_urdf", [](const py::object& path, bool fb) {
          return load_compliant_urdf(py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>(), fb);
        }, py::arg("path"), py::arg("floating_base") = false,
        "Loads a URDF whose joints may carry <flexdyn:compliance> elements (see the README).");
  m.def("load_compliant_urdf_string", &load_compliant_urdf_string, py::arg("xml"),
        py::arg("floating_base") = false, py::arg("source_name") = "<string>");

  {  // URDF loading: strict / repair keywords, and each of Model.warnings as a Python UserWarning
    auto urdf_options = [](bool strict, const py::object& repair) {
      UrdfOptions o;
      o.strict = strict;
      if (!repair.is_none()) {
        if (!py::isinstance<py::str>(repair))
          throw ArgumentError("load_urdf: repair must be None or a string ('clamp'), got " +
                              py::repr(repair).cast<std::string>());
        o.repair = inertia_repair_from_name(repair.cast<std::string>());
      }
      return o;
    };
    auto emit_warnings = [](const Model& mo) {
      for (const auto& w : mo.warnings)
        if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) < 0) throw py::error_already_set();
    };
    m.def("load_urdf", [=](const py::object& path, bool fb, bool strict, const py::object& repair) {
          Model mo = load_urdf(py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>(), fb,
                               urdf_options(strict, repair));
          emit_warnings(mo);
          return mo;
        }, py::arg("path"), py::arg("floating_base") = false, py::arg("strict") = false,
        py::arg("repair") = py::none(),
        "Loads a URDF file (joint order and layout as Pinocchio's parser). strict=True refuses physically "
        "inconsistent inertias (UrdfError) instead of warning; repair='clamp' makes them consistent (see "
        "InertiaRepair::Clamp in io/urdf.hpp). Each of model.warnings is also issued as a UserWarning.");
    m.def("load_urdf_string", [=](const std::string& xml, bool fb, const std::string& source, bool strict,
                                  const py::object& repair) {
          Model mo = load_urdf_string(xml, fb, source, urdf_options(strict, repair));
          emit_warnings(mo);
          return mo;
        }, py::arg("xml"), py::arg("floating_base") = false, py::arg("source_name") = "<string>",
        py::arg("strict") = false, py::arg("repair") = py::none(),
        "Loads a URDF from its XML text (source_name names it in errors and warnings); options as load_urdf.");
  }

  m.def("rnea",
      [](const Model& mo, Data& d, const py::object& q_, const py::object& v_, const py::object& a_,
         const py::object& fext) -> VectorXd {
        const VectorXd q = as_configuration(mo, q_, "rnea");
        const VectorXd v = as_vector(v_, "v", "rnea");
        const VectorXd a = as_vector(a_, "a", "rnea");
        if (fext.is_none()) return rnea(mo, d, q, v, a);
        return rnea(mo, d, q, v, a, external_forces(mo, as_matrix(fext, "fext", "rnea"), "rnea"));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("a"), py::arg("fext") = py::none(),
      "Inverse dynamics tau = M a + C v + g - J^T fext. fext: (njoints, 6) array of [force; moment] "
      "on each body in its joint frame.");
  // ---- batched evaluation: many states in one call (rows of 2-D arrays) ---------------
  {
    using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    using Rows = py::array_t<double, py::array::c_style | py::array::forcecast>;
    // A 2-D float64 C-contiguous view of x (converted once if needed), N rows of `cols` entries;
    // rows are handed to the algorithms in place (they check sizes and finiteness themselves).
    auto rows = [](const py::object& x, const char* name, Eigen::Index cols, const std::string& fn) {
      Rows a = Rows::ensure(x);
      if (!a) throw ArgumentError(fn + ": " + name + " must be a 2-D array of numbers");
      if (a.ndim() != 2 || a.shape(1) != cols)
        throw ArgumentError(fn + ": " + name + " must have shape (N, " + std::to_string(cols) + "), got " +
                            (a.ndim() == 2 ? "(" + std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) + ")"
                                           : std::to_string(a.ndim()) + " dimensions"));
      return a;
    };
    auto row = [](const Rows& a, Eigen::Index k) {
      return Eigen::Map<const VectorXd>(a.data() + k * a.shape(1), a.shape(1));
    };
    auto batch3 = [rows, row](const char* fn_name, auto&& algo) {
      return [rows, row, fn_name, algo](const Model& mo, Data& d, const py::object& Q_, const py::object& V_,
                                        const py::object& X_) {
        const std::string fn = fn_name;
        check_data(mo, d, fn_name);
        const Rows Q = rows(Q_, "q", mo.nq, fn), V = rows(V_, "v", mo.nv, fn), X = rows(X_, "x", mo.nv, fn);
        if (V.shape(0) != Q.shape(0) || X.shape(0) != Q.shape(0))
          throw ArgumentError(fn + ": q, v and the third argument need the same number of rows");
        RowMat out(Q.shape(0), mo.nv);
        {
          py::gil_scoped_release release;
          for (Eigen::Index k = 0; k < Q.shape(0); ++k) out.row(k) = algo(mo, d, row(Q, k), row(V, k), row(X, k)).transpose();
        }
        return out;
      };
    };
    m.def("rnea_batch",
          batch3("rnea_batch", [](const Model& mo, Data& d, const VecRefD& q, const VecRefD& v, const VecRefD& a)
                                   -> const VectorXd& { return rnea(mo, d, q, v, a); }),
          py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("a"),
          "RNEA for every row of q (N x nq), v, a (N x nv); returns N x nv torques. One call, no Python loop.");
    m.def("aba_batch",
          batch3("aba_batch", [](const Model& mo, Data& d, const VecRefD& q, const VecRefD& v, const VecRefD& tau)
                                  -> const VectorXd& { return aba(mo, d, q, v, tau); }),
          py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("tau"),
          "ABA for every row of q (N x nq), v, tau (N x nv); returns N x nv accelerations.");
    m.def("compliant_forward_dynamics_batch",
          [rows, row](const CompliantModel& c, CompliantData& d, const py::object& Q_, const py::object& V_,
                      const py::object& U_) {
            const std::string fn = "compliant_forward_dynamics_batch";
            const Rows Q = rows(Q_, "q", c.nq(), fn), V = rows(V_, "v", c.nv(), fn), U = rows(U_, "u", c.nu(), fn);
            if (V.shape(0) != Q.shape(0) || U.shape(0) != Q.shape(0))
              throw ArgumentError(fn + ": q, v and u need the same number of rows");
            RowMat out(Q.shape(0), c.nv());
            {
              py::gil_scoped_release release;
              VectorXd q(c.nq()), v(c.nv()), u(c.nu());
              for (Eigen::Index k = 0; k < Q.shape(0); ++k) {
                q = row(Q, k);
                v = row(V, k);
                u = row(U, k);
                out.row(k) = compliant_forward_dynamics(c, d, q, v, u).transpose();
              }
            }
            return out;
          },
          py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"),
          "Compliant forward dynamics for every row of q, v, u; returns N x nv accelerations.");
    m.def("small_deformation_forward_dynamics_batch",
          [rows, row](const SmallDeformationModel& s, SmallDeformationData& d, const py::object& X_,
                      const py::object& XD_, const py::object& U_) {
            const std::string fn = "small_deformation_forward_dynamics_batch";
            const Rows X = rows(X_, "x", s.nx(), fn), XD = rows(XD_, "xd", s.nx(), fn), U = rows(U_, "u", s.n(), fn);
            if (XD.shape(0) != X.shape(0) || U.shape(0) != X.shape(0))
              throw ArgumentError(fn + ": x, xd and u need the same number of rows");
            RowMat out(X.shape(0), s.nx());
            {
              py::gil_scoped_release release;
              VectorXd x(s.nx()), xd(s.nx()), u(s.n());
              for (Eigen::Index k = 0; k < X.shape(0); ++k) {
                x = row(X, k);
                xd = row(XD, k);
                u = row(U, k);
                out.row(k) = small_deformation_forward_dynamics<double>(s, d, x, xd, u).transpose();
              }
            }
            return out;
          },
          py::arg("model"), py::arg("data"), py::arg("x"), py::arg("xd"), py::arg("u"),
          "Small-deformation forward dynamics for every row of x, xd (N x nx) and u (N x n).");
  }

  m.def("aba",
      [](const Model& mo, Data& d, const py::object& q_, const py::object& v_, const py::object& tau_,
         const py::object& fext) -> VectorXd {
        const VectorXd q = as_configuration(mo, q_, "aba");
        const VectorXd v = as_vector(v_, "v", "aba");
        const VectorXd tau = as_vector(tau_, "tau", "aba");
        if (fext.is_none()) return aba(mo, d, q, v, tau);
        return aba(mo, d, q, v, tau, external_forces(mo, as_matrix(fext, "fext", "aba"), "aba"));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("fext") = py::none(),
      "Forward dynamics (articulated-body algorithm).");
  m.def("crba", [](const Model& mo, Data& d, const py::object& q_) -> MatrixXd {
        const VectorXd q = as_configuration(mo, q_, "crba"); return crba(mo, d, q); },
        py::arg("model"), py::arg("data"), py::arg("q"), "Joint-space mass matrix M(q), full symmetric.");
  m.def("nonlinear_effects",
        [](const Model& mo, Data& d, const py::object& q_, const py::object& v_) -> VectorXd {
        const VectorXd q = as_configuration(mo, q_, "nonlinear_effects");
        const VectorXd v = as_vector(v_, "v", "nonlinear_effects");
          return nonlinear_effects(mo, d, q, v);
        }, py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"));
  m.def("generalized_gravity",
        [](const Model& mo, Data& d, const py::object& q_) -> VectorXd {
        const VectorXd q = as_configuration(mo, q_, "generalized_gravity"); return generalized_gravity(mo, d, q); },
        py::arg("model"), py::arg("data"), py::arg("q"));
  m.def("forward_kinematics",
      [](const Model& mo, Data& d, const py::object& q_, const py::object& v, const py::object& a) {
        const VectorXd q = as_configuration(mo, q_, "forward_kinematics");
        if (v.is_none() && !a.is_none())
          throw ArgumentError("forward_kinematics: an acceleration a needs a velocity v");
        if (v.is_none()) forward_kinematics(mo, d, q);
        else if (a.is_none()) forward_kinematics(mo, d, q, as_vector(v, "v", "forward_kinematics"));
        else forward_kinematics(mo, d, q, as_vector(v, "v", "forward_kinematics"), as_vector(a, "a", "forward_kinematics"));
        update_frame_placements(mo, d);
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(), py::arg("a") = py::none(),
      "Placements of all joints and frames (data.oMi, data.oMf); with v (and a), velocities (and accelerations).");
  m.def("frame_placement",
      [](const Model& mo, Data& d, const py::object& frame) -> Eigen::Matrix4d {
        check_data(mo, d, "frame_placement");
        return update_frame_placement(mo, d, frame_index(mo, frame)).homogeneous();
      },
      py::arg("model"), py::arg("data"), py::arg("frame"),
      "World placement (4x4) of a frame (name or index) from the last forward_kinematics.");
  m.def("compute_joint_jacobians",
        [](const Model& mo, Data& d, const py::object& q_) -> MatrixXd {
        const VectorXd q = as_configuration(mo, q_, "compute_joint_jacobians"); return compute_joint_jacobians(mo, d, q); },
        py::arg("model"), py::arg("data"), py::arg("q"));
  m.def("frame_jacobian",
      [](const Model& mo, Data& d, const py::object& q_, const py::object& frame, const std::string& reference) {
        const VectorXd q = as_configuration(mo, q_, "frame_jacobian");
        const int id = frame_index(mo, frame);
        const ReferenceFrame ref = reference_from(reference);
        compute_joint_jacobians(mo, d, q);
        MatrixXd J(6, mo.nv);
        frame_jacobian(mo, d, id, ref, J);
        return J;
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("frame"), py::arg("reference") = "world",
      "6 x nv Jacobian of a frame, rows [linear; angular]. reference: 'world' (spatial velocity at the "
      "world origin, world axes), 'local' (frame origin, frame axes) or 'local_world_aligned' (frame "
      "origin, world axes).");
  m.def("neutral", [](const Model& mo) -> VectorXd { return neutral(mo); }, py::arg("model"));
  m.def("random_configuration",
      [](const Model& mo, const py::object& seed) -> VectorXd {
        static std::mt19937 shared_rng(5489u);
        if (seed.is_none()) return random_configuration(mo, shared_rng);
        if (!py::isinstance<py::int_>(seed) || seed.cast<py::int_>() < py::int_(0) ||
            seed.cast<py::int_>() > py::int_(0xFFFFFFFFu))
          throw ArgumentError("random_configuration: seed must be an int in [0, 2**32)");
        std::mt19937 rng(seed.cast<unsigned>());
        return random_configuration(mo, rng);
      },
      py::arg("model"), py::arg("seed") = py::none());
  m.def("integrate",
        [](const Model& mo, const py::object& q_, const py::object& v_) -> VectorXd {
        const VectorXd q = as_configuration(mo, q_, "integrate");
        const VectorXd v = as_vector(v_, "v", "integrate"); return integrate(mo, q, v); },
        py::arg("model"), py::arg("q"), py::arg("v"), "q (+) v: configuration after moving with velocity v for unit time.");
  m.def("normalize",
        [](const Model& mo, const py::object& q_) -> VectorXd {
        const VectorXd q = as_vector(q_, "q", "normalize"); VectorXd out = q; normalize(mo, out); return out; },
        py::arg("model"), py::arg("q"));
  m.def("rnea_derivatives",
      [](const Model& mo, const py::object& q_, const py::object& v_, const py::object& a_) {
        const VectorXd q = as_configuration(mo, q_, "rnea_derivatives");
        const VectorXd v = as_vector(v_, "v", "rnea_derivatives");
        const VectorXd a = as_vector(a_, "a", "rnea_derivatives");
        AutodiffWorkspace ws(mo);
        const RneaDerivatives r = rnea_derivatives(ws, q, v, a);
        return py::make_tuple(r.dtau_dq, r.dtau_dv, r.dtau_da);
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("a"),
      "(dtau/dq, dtau/dv, dtau/da) by forward-mode automatic differentiation; dq is with respect to the "
      "coordinates of q (nv x nq).");
  m.def("aba_derivatives",
      [](const Model& mo, const py::object& q_, const py::object& v_, const py::object& tau_) {
        const VectorXd q = as_configuration(mo, q_, "aba_derivatives");
        const VectorXd v = as_vector(v_, "v", "aba_derivatives");
        const VectorXd tau = as_vector(tau_, "tau", "aba_derivatives");
        AutodiffWorkspace ws(mo);
        const AbaDerivatives r = aba_derivatives(ws, q, v, tau);
        return py::make_tuple(r.dddq_dq, r.dddq_dv, r.dddq_dtau);
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"));
}
