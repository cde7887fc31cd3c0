// Conversions between Python and flexdyn shared by every expose_<folder>.cpp.
//
// Every array argument of every binding arrives as `Array` (any object, named
// numpy.typing.ArrayLike in the signatures and stubs; `OptionalArray` when None is allowed) and is
// read by VectorArg / MatrixArg / float64_array, which name the argument in every error. The policy
// (docs/python.md#array-arguments):
//   - a float64 numpy array in native byte order, aligned and C-contiguous is read in place (no
//     copy, no Python call: the checks read numpy's C structs);
//   - anything else whose dtype numpy casts to float64 safely (bool, any integer, float16, float32,
//     float64 in either byte order; lists, tuples, the buffer protocol, __array__) and any layout
//     (strided, Fortran order, read-only, misaligned) is converted once by numpy to native float64,
//     which reads the byte order and strides from the array's descriptor (never a byte copy);
//   - anything else (complex, long double, object, string, bytes, structured, datetime dtypes; None;
//     ragged lists) raises ArgumentError naming the argument, as does a wrong number of dimensions
//     (0-d included); sizes are checked where the argument is used.
// No binding writes into an array it was given: results go back as fresh numpy arrays (one
// allocation and a copy of the result).
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "flexdyn/flexdyn.hpp"

namespace flexdyn_py {

namespace py = pybind11;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using flexdyn::ArgumentError;

/// An array-like argument, converted in the function body (so errors can name it).
struct Array {
  py::object obj;
};
/// An array-like argument that may be None (the default of optional arguments).
struct OptionalArray : Array {
  bool is_none() const { return obj.is_none(); }
};

}  // namespace flexdyn_py

namespace pybind11 {
namespace detail {
template <>
struct type_caster<flexdyn_py::Array> {
  PYBIND11_TYPE_CASTER(flexdyn_py::Array, const_name("numpy.typing.ArrayLike"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const flexdyn_py::Array& a, return_value_policy, handle) { return a.obj.inc_ref(); }
};
template <>
struct type_caster<flexdyn_py::OptionalArray> {
  PYBIND11_TYPE_CASTER(flexdyn_py::OptionalArray, const_name("numpy.typing.ArrayLike | None"));
  bool load(handle src, bool) {
    value.obj = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const flexdyn_py::OptionalArray& a, return_value_policy, handle) { return a.obj.inc_ref(); }
};
}  // namespace detail
}  // namespace pybind11

namespace flexdyn_py {

/// A 1-D float64 vector argument, read in place when it can be (see the top of this file).
class VectorArg {
 public:
  VectorArg(const py::handle& x, const char* name, const char* fn);
  VectorArg(const Array& x, const char* name, const char* fn) : VectorArg(x.obj, name, fn) {}
  Eigen::Map<const VectorXd> map() const { return Eigen::Map<const VectorXd>(data_, n_); }
  Eigen::Index size() const { return n_; }
  /// ArgumentError unless the vector has n entries, all finite.
  const VectorArg& sized(Eigen::Index n) const;
  const VectorArg& finite() const;

 private:
  const double* data_ = nullptr;
  Eigen::Index n_ = 0;
  py::object keep_;  ///< the array read (converted or the argument itself)
  const char* name_;
  const char* fn_;
};

/// A 2-D float64 array argument (rows x cols), row-major in place or converted once.
class MatrixArg {
 public:
  MatrixArg(const py::handle& x, const char* name, const char* fn);
  MatrixArg(const Array& x, const char* name, const char* fn) : MatrixArg(x.obj, name, fn) {}
  using RowMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
  RowMap map() const { return RowMap(data_, rows_, cols_); }
  Eigen::Index rows() const { return rows_; }
  Eigen::Index cols() const { return cols_; }
  const double* row(Eigen::Index k) const { return data_ + k * cols_; }
  /// ArgumentError unless the shape is (rows or any, cols).
  const MatrixArg& shaped(Eigen::Index rows, Eigen::Index cols) const;

 private:
  const double* data_ = nullptr;
  Eigen::Index rows_ = 0, cols_ = 0;
  py::object keep_;
  const char* name_;
  const char* fn_;
};

/// A copy of an Eigen result as a new numpy array: 1-D for column vectors, else 2-D in C order.
template <typename Derived>
py::array_t<double> to_array(const Eigen::MatrixBase<Derived>& x) {
  if constexpr (Derived::ColsAtCompileTime == 1) {
    py::array_t<double> out(x.size());
    Eigen::Map<VectorXd>(out.mutable_data(), x.size()) = x;
    return out;
  } else {
    py::array_t<double> out({x.rows(), x.cols()});
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.mutable_data(), x.rows(),
                                                                                       x.cols()) = x;
    return out;
  }
}

/// x as a native-endian, C-contiguous float64 numpy array with `ndim` dimensions (a view of x when
/// it is one already), under the policy at the top of this file.
py::array float64_array(const py::handle& x, const char* name, const char* fn, int ndim);
/// A 1-D array of integers (any integer dtype, either byte order, or a list of ints) as ints.
std::vector<int> index_list(const py::handle& x, const char* name, const char* fn);
/// A fixed-size vector or matrix argument (owned copy; the shape checked; the vector's entries
/// finite unless `finite` is false: the matrices' callers check what they need).
Eigen::Vector3d vector3(const py::handle& x, const char* name, const std::string& fn, bool finite = true);
Eigen::Matrix3d matrix3(const py::handle& x, const char* name, const std::string& fn);
Eigen::Matrix4d matrix4(const py::handle& x, const char* name, const std::string& fn);

/// A vector of exactly n finite entries (owned copy).
VectorXd sized_vector(const py::handle& x, const char* name, Eigen::Index n, const std::string& fn);
/// Any-size vector (owned copy), finiteness not checked.
VectorXd as_vector(const py::handle& x, const char* name, const std::string& fn);
/// A 2-D matrix (owned copy).
MatrixXd as_matrix(const py::handle& x, const char* name, const std::string& fn);
std::string shape_of(const MatrixXd& M);

/// A 4x4 homogeneous placement with a rotation block.
flexdyn::SE3 se3_from_matrix(const Eigen::Matrix4d& T, const char* what);
/// os.fspath(path) as a string.
std::string path_string(const py::object& path);

// names, indices and enums
int frame_index(const flexdyn::Model& model, const py::object& frame);
flexdyn::JointType joint_type_from(const std::string& s);
flexdyn::ReferenceFrame reference_from(const std::string& s);
std::string drive_name(flexdyn::DriveType d);
flexdyn::DriveType drive_from(const std::string& s);

// closed chains (expose_closed_chain.cpp): a link, joint or frame by name or index; checked states
int closed_link_arg(const flexdyn::ClosedLinkModel& mo, const py::handle& link, const std::string& fn);
int closed_joint_arg(const flexdyn::ClosedLinkModel& mo, const py::handle& joint, const std::string& fn);
int closed_frame_arg(const flexdyn::ClosedLinkModel& mo, const py::handle& frame, const std::string& fn);
void check_closed_state(const flexdyn::ClosedLinkModel& mo, const flexdyn::ClosedLinkState& x, const std::string& fn);

/// ArgumentError unless data was made for model.
void check_data(const flexdyn::Model& model, const flexdyn::Data& data, const char* fn);
void check_loop_data(const flexdyn::RigidLoopModel& model, const flexdyn::RigidLoopData& data, const std::string& fn);

/// q read in place and checked: its size, finite entries, unit quaternions and (cos, sin) pairs.
VectorArg configuration(const flexdyn::Model& model, const py::handle& q, const char* fn);

}  // namespace flexdyn_py
