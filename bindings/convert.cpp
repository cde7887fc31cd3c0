// Conversions between Python and flexdyn (convert.hpp).
#include "convert.hpp"

#include <climits>
#include <cstring>

namespace flexdyn_py {

using namespace flexdyn;

namespace {

constexpr bool kLittleEndian = true;  // x86_64 and aarch64 Linux

/// True when `a` (a numpy array) holds native-endian float64: readable in place as doubles.
bool native_double(const py::detail::PyArray_Proxy* a) {
  const auto* d = py::detail::array_descriptor_proxy(a->descr);
  const bool native = d->byteorder == '=' || d->byteorder == '|' || d->byteorder == (kLittleEndian ? '<' : '>');
  return d->type_num == py::detail::npy_api::NPY_DOUBLE_ && native &&
         (a->flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_);
}

std::string shape_text(const py::detail::PyArray_Proxy* a) {
  std::string s = "(";
  for (int k = 0; k < a->nd; ++k) s += (k ? ", " : "") + std::to_string(a->dimensions[k]);
  return s + (a->nd == 1 ? ",)" : ")");
}

std::string dtype_text(const py::array& arr) { return py::str(arr.dtype()).cast<std::string>(); }

/// x as a numpy array (a view of x when it is one); ArgumentError when numpy cannot make one.
py::array any_array(const py::handle& x, const char* name, const char* fn, const char* expected) {
  if (x.is_none()) throw ArgumentError(std::string(fn) + ": " + name + " is None, expected " + expected);
  const auto& api = py::detail::npy_api::get();
  if (api.PyArray_Check_(x.ptr())) return py::reinterpret_borrow<py::array>(x);
  auto arr = py::reinterpret_steal<py::array>(
      api.PyArray_FromAny_(x.ptr(), nullptr, 0, 0, py::detail::npy_api::NPY_ARRAY_ENSUREARRAY_, nullptr));
  if (!arr) {
    const py::error_already_set why;  // numpy's reason (e.g. an inhomogeneous shape); clears the error
    throw ArgumentError(std::string(fn) + ": " + name + " is not an array of numbers (expected " + expected +
                        "): " + why.what());
  }
  return arr;
}

/// x as a numpy array whose dtype numpy casts to float64 safely: bool, integers, float16/32/64 in
/// either byte order; ArgumentError otherwise (complex, long double, object, strings, ...).
py::array real_array(const py::handle& x, const char* name, const char* fn, const char* expected) {
  py::array arr = any_array(x, name, fn, expected);
  const auto* d = py::detail::array_descriptor_proxy(py::detail::array_proxy(arr.ptr())->descr);
  const bool real = d->kind == 'b' || d->kind == 'i' || d->kind == 'u' || (d->kind == 'f' && arr.itemsize() <= 8);
  if (!real)
    throw ArgumentError(std::string(fn) + ": " + name + " must be an array of real numbers (a dtype that converts "
                        "to float64 without loss), got dtype " + dtype_text(arr) + " (expected " + expected + ")");
  return arr;
}

/// A native-endian, aligned, C-contiguous float64 copy or view of a real array (numpy reads the
/// byte order, strides and dtype from the array's descriptor).
py::array as_native_doubles(const py::array& arr) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(arr);
  if (!a) throw py::error_already_set();
  return std::move(a);
}

const char* dims_text(int ndim) {
  return ndim == 1 ? "a 1-D array of numbers" : ndim == 2 ? "a 2-D array of numbers" : "an array of numbers";
}

}  // namespace

VectorArg::VectorArg(const py::handle& x, const char* name, const char* fn) : name_(name), fn_(fn) {
  const auto& api = py::detail::npy_api::get();
  if (api.PyArray_Check_(x.ptr())) {  // the fast path: read in place
    const auto* a = py::detail::array_proxy(x.ptr());
    if (a->nd == 1 && native_double(a) && (a->strides[0] == sizeof(double) || a->dimensions[0] <= 1)) {
      data_ = reinterpret_cast<const double*>(a->data);
      n_ = a->dimensions[0];
      return;  // x outlives the call that made this argument
    }
  }
  py::array arr = real_array(x, name, fn, "a 1-D array of numbers");
  const auto* a = py::detail::array_proxy(arr.ptr());
  if (a->nd != 1)
    throw ArgumentError(std::string(fn) + ": " + name + " must be a 1-D array, got shape " + shape_text(a));
  keep_ = as_native_doubles(arr);
  const auto* c = py::detail::array_proxy(keep_.ptr());
  data_ = reinterpret_cast<const double*>(c->data);
  n_ = c->dimensions[0];
}

const VectorArg& VectorArg::sized(Eigen::Index n) const {
  if (n_ != n)
    throw ArgumentError(std::string(fn_) + ": " + name_ + " has size " + std::to_string(n_) + ", expected " +
                        std::to_string(n));
  return finite();
}

const VectorArg& VectorArg::finite() const {
  if (!map().allFinite()) throw ArgumentError(std::string(fn_) + ": " + name_ + " has non-finite entries");
  return *this;
}

MatrixArg::MatrixArg(const py::handle& x, const char* name, const char* fn) : name_(name), fn_(fn) {
  const auto& api = py::detail::npy_api::get();
  if (api.PyArray_Check_(x.ptr())) {
    const auto* a = py::detail::array_proxy(x.ptr());
    if (a->nd == 2 && native_double(a) && (a->flags & py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_)) {
      data_ = reinterpret_cast<const double*>(a->data);
      rows_ = a->dimensions[0];
      cols_ = a->dimensions[1];
      return;
    }
  }
  py::array arr = real_array(x, name, fn, "a 2-D array of numbers");
  const auto* a = py::detail::array_proxy(arr.ptr());
  if (a->nd != 2)
    throw ArgumentError(std::string(fn) + ": " + name + " must be a 2-D array, got shape " + shape_text(a));
  keep_ = as_native_doubles(arr);
  const auto* c = py::detail::array_proxy(keep_.ptr());
  data_ = reinterpret_cast<const double*>(c->data);
  rows_ = c->dimensions[0];
  cols_ = c->dimensions[1];
}

const MatrixArg& MatrixArg::shaped(Eigen::Index rows, Eigen::Index cols) const {
  if ((rows >= 0 && rows_ != rows) || cols_ != cols)
    throw ArgumentError(std::string(fn_) + ": " + name_ + " must have shape (" +
                        (rows >= 0 ? std::to_string(rows) : std::string("N")) + ", " + std::to_string(cols) +
                        "), got (" + std::to_string(rows_) + ", " + std::to_string(cols_) + ")");
  return *this;
}

py::array float64_array(const py::handle& x, const char* name, const char* fn, int ndim) {
  py::array arr = real_array(x, name, fn, dims_text(ndim));
  const auto* a = py::detail::array_proxy(arr.ptr());
  if (a->nd != ndim)
    throw ArgumentError(std::string(fn) + ": " + name + " must be a " + std::to_string(ndim) + "-D array, got shape " +
                        shape_text(a));
  return as_native_doubles(arr);
}

std::vector<int> index_list(const py::handle& x, const char* name, const char* fn) {
  py::array arr = any_array(x, name, fn, "a 1-D array of integers");
  const auto* a = py::detail::array_proxy(arr.ptr());
  const char kind = py::detail::array_descriptor_proxy(a->descr)->kind;
  if (kind != 'i' && kind != 'u')
    throw ArgumentError(std::string(fn) + ": " + name + " must be integers, got dtype " + dtype_text(arr));
  if (a->nd != 1)
    throw ArgumentError(std::string(fn) + ": " + name + " must be a 1-D array of integers, got shape " + shape_text(a));
  const auto ints = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(arr);
  if (!ints) throw py::error_already_set();
  std::vector<int> out;
  for (py::ssize_t k = 0; k < ints.size(); ++k) {
    const long long v = ints.data()[k];
    if (v < INT_MIN || v > INT_MAX) throw ArgumentError(std::string(fn) + ": " + name + " has an entry out of range");
    out.push_back(static_cast<int>(v));
  }
  return out;
}

Eigen::Vector3d vector3(const py::handle& x, const char* name, const std::string& fn, bool finite) {
  if (finite) return sized_vector(x, name, 3, fn);
  const VectorArg v(x, name, fn.c_str());
  if (v.size() != 3)
    throw ArgumentError(fn + ": " + name + " has size " + std::to_string(v.size()) + ", expected 3");
  return v.map();
}

namespace {
template <int N>
Eigen::Matrix<double, N, N> square(const py::handle& x, const char* name, const std::string& fn) {
  const MatrixArg M(x, name, fn.c_str());
  M.shaped(N, N);
  return M.map();
}
}  // namespace

Eigen::Matrix3d matrix3(const py::handle& x, const char* name, const std::string& fn) { return square<3>(x, name, fn); }
Eigen::Matrix4d matrix4(const py::handle& x, const char* name, const std::string& fn) { return square<4>(x, name, fn); }

VectorXd as_vector(const py::handle& x, const char* name, const std::string& fn) {
  return VectorArg(x, name, fn.c_str()).map();
}

VectorXd sized_vector(const py::handle& x, const char* name, Eigen::Index n, const std::string& fn) {
  const VectorArg a(x, name, fn.c_str());
  a.sized(n);
  return a.map();
}

MatrixXd as_matrix(const py::handle& x, const char* name, const std::string& fn) {
  return MatrixArg(x, name, fn.c_str()).map();
}

std::string shape_of(const MatrixXd& M) { return "(" + std::to_string(M.rows()) + ", " + std::to_string(M.cols()) + ")"; }

SE3 se3_from_matrix(const Eigen::Matrix4d& T, const char* what) {
  if (!T.allFinite()) throw ArgumentError(std::string(what) + ": the 4x4 placement has non-finite entries");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw ArgumentError(std::string(what) + ": the rotation block of the 4x4 placement is not a rotation");
  return SE3(R, T.topRightCorner<3, 1>());
}

std::string path_string(const py::object& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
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

JointType joint_type_from(const std::string& s) {
  if (s == "revolute") return JointType::Revolute;
  if (s == "revolute_unbounded" || s == "continuous") return JointType::RevoluteUnbounded;
  if (s == "prismatic") return JointType::Prismatic;
  if (s == "free_flyer" || s == "floating") return JointType::FreeFlyer;
  if (s == "planar") return JointType::Planar;
  throw ArgumentError("unknown joint type '" + s + "' (expected revolute, revolute_unbounded, prismatic, planar or "
                      "free_flyer)");
}

ReferenceFrame reference_from(const std::string& s) {
  if (s == "world") return ReferenceFrame::World;
  if (s == "local") return ReferenceFrame::Local;
  if (s == "local_world_aligned") return ReferenceFrame::LocalWorldAligned;
  throw ArgumentError("reference must be 'world', 'local' or 'local_world_aligned', not '" + s + "'");
}

std::string drive_name(DriveType d) {
  return d == DriveType::Gear ? "gear" : d == DriveType::Direct ? "direct" : "passive";
}

DriveType drive_from(const std::string& s) {
  if (s == "gear") return DriveType::Gear;
  if (s == "direct") return DriveType::Direct;
  if (s == "passive") return DriveType::Passive;
  throw ArgumentError("drive must be 'gear', 'direct' or 'passive', not '" + s + "'");
}

void check_data(const Model& model, const Data& data, const char* fn) { flexdyn::detail::check_data(model, data, fn); }

void check_loop_data(const RigidLoopModel& mo, const RigidLoopData& d, const std::string& fn) {
  if (!d.fits(mo) || !d.tree_dual.fits(mo.tree_dual))
    throw ArgumentError(fn + ": data was not created for this model (use RigidLoopData(model) / model.create_data())");
}

VectorArg configuration(const Model& model, const py::handle& q, const char* fn) {
  VectorArg a(q, "q", fn);
  check_configuration(model, a.map(), fn);
  return a;
}

}  // namespace flexdyn_py
