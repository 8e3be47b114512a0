// The _stepmap Python module (imported as `stepmap`): the mapping API, the footstep planner and
// the file formats of stepmap, on NumPy arrays. This file holds the module itself, its exception,
// the Vulkan device list and the small value types (Grid, Camera, Calibration, ColourClass); the
// maps, the planner, the files and recordings are bound in bind_mapping.cpp, bind_planner.cpp,
// bind_files.cpp and bind_recording.cpp.
//
// Exceptions (every function and method):
//  - ValueError: an argument is malformed (NumPy dtype, shape, layout, a non-finite or non-rigid
//    pose, a sensor index not set up); checked before the library sees anything.
//  - stepmap.Error (a RuntimeError): the library refused or failed (a setting, a frame, a file,
//    no Vulkan device), with the library's message.
//  - TypeError: pybind11's own, when an argument is not of the type a parameter takes.
// No input crashes the interpreter; devices() never raises.
#include <cmath>
#include <string>
#include <vector>

#include "bindings.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/pose.h"
#include "stepmap/runtime/capabilities.h"
#include "stepmap/runtime/context.h"
#include "stepmap/version.h"

namespace stepmap::python {

namespace {

// What `stepmap devices --json` says of a device, less the memory tables.
py::dict device_dict(const vk::DeviceSnapshot& d, bool chosen) {
  py::dict out;
  out["index"] = d.index;
  out["name"] = d.name;
  out["type"] = std::string(vk::to_string(d.type));
  out["api_version"] = vk::api_version_string(d.api_version);
  out["driver"] = d.driver_name;
  out["driver_info"] = d.driver_info;
  out["subgroup_size"] = d.subgroup_size;
  out["timestamp_valid_bits"] = d.timestamp_valid_bits;
  out["storage_buffer_8bit"] = d.storage_buffer_8bit;
  out["float32_atomic_min_max"] = d.float32_atomic_min_max;
  const auto why = vk::rejection_reason(d);
  out["usable"] = !why.has_value();
  out["rejected_because"] = why ? py::object(py::str(*why)) : py::object(py::none());
  out["chosen"] = chosen;
  return out;
}

// Every Vulkan device, as `stepmap devices` lists them; empty when there is no Vulkan at all.
py::list devices(const std::string& selector) {
  py::list out;
  try {
    auto instance = vk::Instance::create();
    if (!instance) return out;
    auto found = vk::snapshot_devices(instance->get());
    if (!found) return out;
    auto chosen = vk::choose_device(*found, selector);
    for (const auto& d : *found) out.append(device_dict(d, chosen.ok() && *chosen == d.index));
  } catch (const std::exception&) {
    return py::list();  // never raises: no devices is an answer
  }
  return out;
}

void bind_grid(py::module_& m) {
  py::class_<GridSpec>(m, "Grid",
                       "The floor grid every map shares. Cell (i, j) covers [x0 + i*res, x0 + "
                       "(i+1)*res) x [y0 + j*res, ...); a layer is a (height, width) array whose "
                       "row 0 is the lowest y. Read-only.")
      .def(py::init([](double x0, double y0, double width_m, double height_m, double res) {
             return unwrap(grid_from_extent(x0, y0, width_m, height_m, res));
           }),
           py::arg("x0"), py::arg("y0"), py::arg("width_m"), py::arg("height_m"),
           py::arg("resolution"),
           "From an extent in metres: cells = round(extent / resolution). Raises stepmap.Error "
           "for a bad extent.")
      .def_static(
          "parse", [](const std::string& text) { return unwrap(parse_grid(text)); },
          py::arg("text"), "From the command line's form \"x0,y0,width_m,height_m,res\".")
      .def_readonly("x0", &GridSpec::x0)
      .def_readonly("y0", &GridSpec::y0)
      .def_readonly("resolution", &GridSpec::resolution)
      .def_readonly("width", &GridSpec::width, "cells along x")
      .def_readonly("height", &GridSpec::height, "cells along y")
      .def_property_readonly("width_m", &GridSpec::width_m)
      .def_property_readonly("height_m", &GridSpec::height_m)
      .def_property_readonly("cell_count", &GridSpec::cell_count)
      .def_property_readonly(
          "shape", [](const GridSpec& g) { return py::make_tuple(g.height, g.width); },
          "(height, width): the shape of a layer's array")
      .def(
          "cell_centre",
          [](const GridSpec& g, std::uint32_t i, std::uint32_t j) {
            return py::make_tuple(g.cell_centre_x(i), g.cell_centre_y(j));
          },
          py::arg("i"), py::arg("j"))
      .def(
          "__eq__", [](const GridSpec& a, const GridSpec& b) { return a == b; }, py::is_operator())
      .def("__repr__", [](const GridSpec& g) { return to_string(g); });
}

void bind_camera(py::module_& m) {
  auto camera =
      py::class_<CameraModel>(m, "Camera",
                              "Pinhole intrinsics with OpenCV's distortion (k1, k2, p1, p2, k3, "
                              "k4, k5, k6). Fields are read and written directly.")
          .def(py::init([](std::uint32_t w, std::uint32_t h, double fx, double fy, double cx,
                           double cy, const std::vector<double>& distortion) {
                 CameraModel c{w, h, fx, fy, cx, cy, {}};
                 if (!distortion.empty()) {
                   auto d = distortion_from_opencv(distortion);
                   if (!d) bad_argument("distortion: " + d.message());
                   c.distortion = *d;
                 }
                 return c;
               }),
               py::arg("width") = 0, py::arg("height") = 0, py::arg("fx") = 0.0,
               py::arg("fy") = 0.0, py::arg("cx") = 0.0, py::arg("cy") = 0.0,
               py::arg("distortion") = std::vector<double>{})
          .def_readwrite("width", &CameraModel::width)
          .def_readwrite("height", &CameraModel::height)
          .def_readwrite("fx", &CameraModel::fx)
          .def_readwrite("fy", &CameraModel::fy)
          .def_readwrite("cx", &CameraModel::cx)
          .def_readwrite("cy", &CameraModel::cy)
          .def_property(
              "distortion", [](const CameraModel& c) { return py::cast(c.distortion.as_opencv()); },
              [](CameraModel& c, const std::vector<double>& v) {
                auto d = distortion_from_opencv(v);
                if (!d) bad_argument("distortion: " + d.message());
                c.distortion = *d;
              },
              "the 8 coefficients in OpenCV's order; set from 4, 5 or 8 (ValueError else)")
          .def(
              "validate", [](const CameraModel& c) { check(validate(c)); },
              "Raises stepmap.Error when the model is not usable (sizes, focal lengths).")
          .def("__repr__", [](const CameraModel& c) { return to_string(c); });
  using D = double Distortion::*;
  const std::pair<const char*, D> terms[] = {{"k1", &Distortion::k1}, {"k2", &Distortion::k2},
                                             {"p1", &Distortion::p1}, {"p2", &Distortion::p2},
                                             {"k3", &Distortion::k3}, {"k4", &Distortion::k4},
                                             {"k5", &Distortion::k5}, {"k6", &Distortion::k6}};
  for (const auto& [name, member] : terms) {
    camera.def_property(
        name, [member](const CameraModel& c) { return c.distortion.*member; },
        [member](CameraModel& c, double v) { c.distortion.*member = v; });
  }
}

void bind_calibration(py::module_& m) {
  using C = CameraCalibration;
  py::class_<C>(m, "Calibration",
                "A camera calibration file's contents (OpenCV FileStorage YAML); fields read and "
                "written directly.")
      .def(py::init([](const CameraModel& camera, double depth_scale) {
             C c;
             c.camera = camera;
             c.depth_scale = depth_scale;
             return c;
           }),
           py::arg("camera") = CameraModel{}, py::arg("depth_scale") = 0.0)
      .def_readwrite("camera", &C::camera)
      .def_readwrite("rms_px", &C::rms_px)
      .def_readwrite("per_view_rms_px", &C::per_view_rms_px)
      .def_readwrite("flags", &C::flags)
      .def_readwrite("board_width", &C::board_width)
      .def_readwrite("board_height", &C::board_height)
      .def_readwrite("square_size_m", &C::square_size_m)
      .def_readwrite("distortion_terms", &C::distortion_terms)
      .def_readwrite("floor_rms_px", &C::floor_rms_px)
      .def_readwrite("depth_scale", &C::depth_scale, "depth cameras: PNG counts per metre")
      .def_readwrite("offset_mask", &C::offset_mask)
      .def_readwrite("offset_valid_near", &C::offset_valid_near)
      .def_readwrite("offset_valid_far", &C::offset_valid_far)
      .def_readwrite("calibration_time", &C::calibration_time)
      .def_property(
          "T_world_cam",
          [](const C& c) -> py::object {
            return c.T_world_cam ? py::object(pose_array(*c.T_world_cam)) : py::object(py::none());
          },
          [](C& c, py::object pose) {
            if (pose.is_none()) {
              c.T_world_cam.reset();
            } else {
              c.T_world_cam = to_pose(pose, "T_world_cam");
            }
          },
          "a fixed camera's floor pose (4x4), or None")
      .def("__repr__", [](const C& c) {
        return "Calibration(" + to_string(c.camera) + ", rms_px=" + std::to_string(c.rms_px) +
               ", depth_scale=" + std::to_string(c.depth_scale) + ")";
      });
}

void bind_colour_class(py::module_& m) {
  py::class_<ColourClass>(m, "ColourClass",
                          "A colour class of the floor segmentation: inclusive Y, U, V "
                          "thresholds (lo, hi) and an RGB display colour.")
      .def(py::init([](std::string name, std::array<std::uint8_t, 3> lo,
                       std::array<std::uint8_t, 3> hi, std::array<std::uint8_t, 3> display) {
             return ColourClass{std::move(name), lo, hi, display};
           }),
           py::arg("name"), py::arg("lo") = std::array<std::uint8_t, 3>{0, 0, 0},
           py::arg("hi") = std::array<std::uint8_t, 3>{255, 255, 255},
           py::arg("display") = std::array<std::uint8_t, 3>{255, 0, 0})
      .def_readwrite("name", &ColourClass::name)
      .def_readwrite("lo", &ColourClass::lo)
      .def_readwrite("hi", &ColourClass::hi)
      .def_readwrite("display", &ColourClass::display)
      .def(
          "contains_rgb",
          [](const ColourClass& c, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
            return c.contains(rgb_to_yuv(r, g, b));
          },
          py::arg("r"), py::arg("g"), py::arg("b"))
      .def("__repr__", [](const ColourClass& c) { return "ColourClass('" + c.name + "')"; });
}

}  // namespace

void bind_core(py::module_& m) {
  m.def("devices", &devices, py::arg("selector") = "",
        "The Vulkan devices found, as `stepmap devices` lists them: a list of dicts (index, "
        "name, type, api_version, driver, usable, rejected_because, chosen, ...). `chosen` marks "
        "the device `selector` (an index or a name substring; empty: the best) picks. An empty "
        "list when there is no Vulkan; never raises.");
  bind_grid(m);
  bind_camera(m);
  bind_calibration(m);
  bind_colour_class(m);
  m.def(
      "upright_pose",
      [](double x, double y, double z, double yaw) {
        return pose_array(upright_pose(x, y, z, yaw));
      },
      py::arg("x"), py::arg("y"), py::arg("z"), py::arg("yaw"),
      "A 4x4 pose turned about world z only (x forward on the floor).");
  m.def(
      "look_at",
      [](const std::array<double, 3>& eye, const std::array<double, 3>& target) {
        return pose_array(unwrap(look_at(Eigen::Vector3d(eye[0], eye[1], eye[2]),
                                         Eigen::Vector3d(target[0], target[1], target[2]))));
      },
      py::arg("eye"), py::arg("target"),
      "T_world_cam (4x4) of a camera at `eye` looking at `target`, its image x axis level; "
      "stepmap.Error when the axis is (nearly) vertical.");
  m.def(
      "check_pose", [](py::handle pose) { return pose_array(to_pose(pose, "pose")); },
      py::arg("pose"),
      "The pose as a float64 4x4 array when it is a finite rigid transform; ValueError else.");
}

}  // namespace stepmap::python

PYBIND11_MODULE(_stepmap, m) {
  namespace py = pybind11;
  using namespace stepmap::python;
  m.doc() =
      "stepmap: online floor maps on Vulkan (or the host reference) and footstep planning for "
      "biped robots. Maps are NumPy arrays of shape (rows, columns), row 0 the lowest y.";
  m.attr("__version__") = stepmap::kVersion;
  py::register_exception<StepmapError>(m, "Error", PyExc_RuntimeError);
  m.attr("Error").attr("__doc__") =
      "What the stepmap library reports: a setting or frame it refuses, a file it cannot read or "
      "write, no Vulkan device, a lost device. A subclass of RuntimeError.";
  bind_core(m);
  bind_files(m);
  bind_mapping(m);
  bind_planner(m);
  bind_recording(m);
}
