#pragma once
// What the files of the _stepmap module share: the exception the C++ errors become, and the
// checked crossings between NumPy arrays and the library's types.
//
// Guarantees:
//  - An error a C++ Result or Status reports becomes stepmap.Error (a RuntimeError) carrying its
//    message; a malformed argument (type, dtype, shape, layout, a non-finite or non-rigid pose)
//    becomes ValueError naming the argument, before any C++ call sees it.
//  - checked_array() hands out an array only when it is a NumPy array of exactly the dtype, the
//    shape, C-contiguous and aligned, so its bytes can be read as a std::span without a copy.
//  - owned_array() gives a vector's storage to NumPy without a copy; view_array() views memory
//    that `base` keeps alive, read-only.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_model.h"

namespace stepmap::python {

namespace py = pybind11;
using Shape = std::vector<py::ssize_t>;
using Path = std::filesystem::path;  // str or os.PathLike from Python

// Registered as stepmap.Error, a subclass of RuntimeError.
struct StepmapError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <class T>
T unwrap(Result<T>&& r) {
  if (!r) throw StepmapError(r.message());
  return std::move(r).value();
}
inline void check(const Status& s) {
  if (!s) throw StepmapError(s.message());
}
[[noreturn]] inline void bad_argument(const std::string& message) {
  throw py::value_error(message);
}

inline std::string type_name(py::handle obj) {
  return Py_TYPE(obj.ptr())->tp_name;
}

inline std::string shape_text(const Shape& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

inline Shape shape_of(const py::array& a) {
  return Shape(a.shape(), a.shape() + a.ndim());
}

inline bool is_ndarray(py::handle obj) {
  return py::isinstance<py::array>(obj);
}

// Whether `a` holds T exactly (byte order included).
template <class T>
bool has_dtype(const py::array& a) {
  return py::isinstance<py::array_t<T>>(a);
}

inline void require_layout(const py::array& a, const std::string& name) {
  const int flags = py::detail::array_proxy(a.ptr())->flags;
  if (!(flags & py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_))
    bad_argument(name +
                 ": the array is not C-contiguous (a transposed or sliced view?); pass "
                 "numpy.ascontiguousarray(...)");
  if (!(flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_))
    bad_argument(name + ": the array's data is not aligned");
}

inline void require_shape(const py::array& a, const Shape& shape, const std::string& name,
                          const std::string& what) {
  if (shape_of(a) != shape)
    bad_argument(name + ": shape " + shape_text(shape_of(a)) + ", expected " + shape_text(shape) +
                 " (" + what + ")");
}

// `obj` as an array of T with `shape`, C-contiguous and aligned; ValueError naming `name` else.
template <class T>
py::array checked_array(py::handle obj, const Shape& shape, const std::string& name,
                        const std::string& what) {
  if (!is_ndarray(obj)) bad_argument(name + ": expected a NumPy array, got " + type_name(obj));
  auto a = py::reinterpret_borrow<py::array>(obj);
  if (!has_dtype<T>(a))
    bad_argument(name + ": dtype " + std::string(py::str(a.dtype())) + ", expected " +
                 std::string(py::str(py::dtype::of<T>())));
  require_shape(a, shape, name, what);
  require_layout(a, name);
  return a;
}

// A vector's storage handed to NumPy without a copy: the array owns it.
template <class Scalar, class Container>
py::array owned_array(Container&& c, const Shape& shape, const Shape& strides = {}) {
  auto holder = std::make_unique<Container>(std::forward<Container>(c));
  const void* data = holder->data();
  py::capsule owner(holder.get(), [](void* p) { delete static_cast<Container*>(p); });
  holder.release();
  return py::array(py::dtype::of<Scalar>(), shape, strides, data, owner);
}

// A read-only view of memory that `base` keeps alive.
template <class Scalar>
py::array view_array(const Scalar* data, const Shape& shape, py::handle base,
                     const Shape& strides = {}) {
  py::array a(py::dtype::of<Scalar>(), shape, strides, data, base);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// (rows, columns) of a layer on `grid`: row 0 is the lowest y (DESIGN.md, Conventions/Grids).
inline Shape grid_shape(const GridSpec& grid) {
  return {static_cast<py::ssize_t>(grid.height), static_cast<py::ssize_t>(grid.width)};
}

// A finite 4x4 rigid transform (validate_pose's test: rotation orthonormal with determinant +1
// to 1e-6, last row 0 0 0 1); anything array-like that NumPy turns into float64.
inline Pose to_pose(py::handle obj, const std::string& name) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) bad_argument(name + ": expected a 4x4 array of numbers, got " + type_name(obj));
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    bad_argument(name + ": a pose is a 4x4 matrix, got shape " + shape_text(shape_of(a)));
  Pose pose;
  const auto m = a.unchecked<2>();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = m(r, c);
  }
  if (Status ok = validate_pose(pose, name.c_str()); !ok) bad_argument(ok.message());
  return pose;
}

inline py::array pose_array(const Pose& pose) {
  py::array_t<double> a({4, 4});
  auto m = a.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = pose.matrix()(r, c);
  }
  return a;
}

// A robot: a Robot object, or a preset name or YAML path for load_robot (stepmap.Error when it
// cannot be loaded). Defined in bind_planner.cpp.
RobotModel robot_from(py::handle robot);

void bind_core(py::module_& m);
void bind_files(py::module_& m);
void bind_mapping(py::module_& m);
void bind_planner(py::module_& m);
void bind_recording(py::module_& m);

}  // namespace stepmap::python
