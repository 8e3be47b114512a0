// The file formats of stepmap for Python: map_server occupancy maps, height maps, calibration
// files, colour thresholds, motion-capture trials (TRC, C3D), RGB images and depth images.
//
// Guarantees: every reader returns NumPy arrays that own the data the C++ reader produced (no
// copy); every writer checks its arrays' dtype, shape and layout against the grid first
// (ValueError) and raises stepmap.Error with the library's message when the file cannot be read
// or written (a missing file included).
#include <cstring>
#include <string>
#include <vector>

#include "bindings.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/map_picture.h"
#include "stepmap/core/mocap.h"
#include "stepmap/core/occupancy_grid.h"

namespace stepmap::python {

namespace {

static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "positions are packed x, y, z");

template <class T>
std::vector<T> copied(const py::array& a) {
  std::vector<T> v(static_cast<std::size_t>(a.size()));
  if (!v.empty()) std::memcpy(v.data(), a.data(), v.size() * sizeof(T));
  return v;
}

py::tuple read_occupancy(const Path& path) {
  OccupancyGrid map = unwrap(read_occupancy_map(path.string()));
  const GridSpec grid = map.grid;
  return py::make_tuple(owned_array<std::int8_t>(std::move(map.cells), grid_shape(grid)), grid);
}

void write_occupancy(const Path& path, py::handle cells, const GridSpec& grid) {
  auto a =
      checked_array<std::int8_t>(cells, grid_shape(grid), "cells", "the grid's rows x columns");
  check(write_occupancy_map(path.string(), OccupancyGrid{grid, copied<std::int8_t>(a)}));
}

py::tuple read_heights(const Path& path) {
  HeightMap map = unwrap(read_height_map(path.string()));
  const GridSpec grid = map.grid;
  return py::make_tuple(owned_array<float>(std::move(map.height), grid_shape(grid)), grid);
}

HeightMap height_map_of(py::handle heights, const GridSpec& grid) {
  auto a = checked_array<float>(heights, grid_shape(grid), "heights", "the grid's rows x columns");
  return HeightMap{grid, copied<float>(a)};
}

// A trial as Python sees it: positions (frames, markers, 3) in metres, NaN where unseen.
py::dict mocap_dict(MocapFile&& file) {
  MocapTrial& t = file.trial;
  const auto frames = static_cast<py::ssize_t>(t.frame_count());
  const auto markers = static_cast<py::ssize_t>(t.marker_count());
  py::dict out;
  out["labels"] = t.labels;
  out["rate_hz"] = t.rate_hz;
  out["first_frame"] = t.first_frame;
  out["units"] = file.units;
  out["notes"] = file.notes;
  out["times"] = owned_array<double>(std::move(t.times), Shape{frames});
  if (t.positions.size() != static_cast<std::size_t>(frames * markers))
    throw StepmapError("mocap trial: " + std::to_string(t.positions.size()) + " positions for " +
                       std::to_string(frames) + " frames of " + std::to_string(markers) +
                       " markers");
  const auto d = static_cast<py::ssize_t>(sizeof(double));
  out["positions"] = owned_array<double>(std::move(t.positions), Shape{frames, markers, 3},
                                         Shape{markers * 3 * d, 3 * d, d});
  return out;
}

void write_trial(const Path& path, const std::vector<std::string>& labels, py::handle positions,
                 py::handle times, double rate_hz, std::uint32_t first_frame) {
  if (!is_ndarray(positions) || py::reinterpret_borrow<py::array>(positions).ndim() != 3)
    bad_argument("positions: expected a float64 array of (frames, markers, 3)");
  const auto frames = py::reinterpret_borrow<py::array>(positions).shape(0);
  const auto markers = static_cast<py::ssize_t>(labels.size());
  auto p =
      checked_array<double>(positions, {frames, markers, 3}, "positions", "frames x labels x 3");
  auto t = checked_array<double>(times, {frames}, "times", "one per frame");
  MocapTrial trial;
  trial.rate_hz = rate_hz;
  trial.first_frame = first_frame;
  trial.labels = labels;
  trial.times = copied<double>(t);
  trial.positions.resize(static_cast<std::size_t>(frames * markers));
  const auto* xyz = static_cast<const double*>(p.data());
  for (std::size_t k = 0; k < trial.positions.size(); ++k)
    trial.positions[k] = Eigen::Vector3d(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
  check(validate(trial));
  check(write_mocap(path.string(), trial));
}

void bind_map_files(py::module_& m) {
  m.def("read_occupancy_map", &read_occupancy, py::arg("yaml_path"),
        "A map_server map (YAML + image) -> (cells, grid): cells int8 (height, width), 0 free "
        ".. 100 occupied, -1 unknown, row 0 the lowest y. stepmap.Error when it cannot be read.");
  m.def("write_occupancy_map", &write_occupancy, py::arg("yaml_path"), py::arg("cells"),
        py::arg("grid"),
        "Writes <stem>.yaml and <stem>.pgm (trinary) from int8 cells of grid.shape.");
  m.def("read_height_map", &read_heights, py::arg("yaml_path"),
        "A height map (YAML + float TIFF) -> (heights, grid): float32 (height, width) metres, "
        "NaN unknown, row 0 the lowest y.");
  m.def(
      "write_height_map",
      [](const Path& path, py::handle heights, const GridSpec& grid) {
        check(write_height_map(path.string(), height_map_of(heights, grid)));
      },
      py::arg("yaml_path"), py::arg("heights"), py::arg("grid"),
      "Writes <stem>.yaml and <stem>.tiff from float32 heights of grid.shape.");
  m.def(
      "write_height_png",
      [](const Path& path, py::handle heights, const GridSpec& grid, float low, float high) {
        check(write_height_png(path.string(), height_map_of(heights, grid), low, high));
      },
      py::arg("png_path"), py::arg("heights"), py::arg("grid"), py::arg("low") = -0.05f,
      py::arg("high") = 0.6f, "A colour-mapped picture of the heights for people.");
}

void bind_sensor_files(py::module_& m) {
  m.def(
      "read_calibration", [](const Path& path) { return unwrap(read_calibration(path.string())); },
      py::arg("path"), "A calibration file -> Calibration (its camera, depth_scale, ...).");
  m.def(
      "write_calibration",
      [](const Path& path, const CameraCalibration& c) {
        check(write_calibration(path.string(), c));
      },
      py::arg("path"), py::arg("calibration"));
  m.def(
      "write_ros_camera_info",
      [](const Path& path, const CameraCalibration& c, const std::string& name) {
        check(write_ros_camera_info(path.string(), c, name));
      },
      py::arg("path"), py::arg("calibration"), py::arg("camera_name"));
  m.def(
      "read_colour_classes",
      [](const Path& path) { return unwrap(read_colour_classes(path.string())); }, py::arg("path"),
      "A thresholds file -> list of ColourClass.");
  m.def(
      "write_colour_classes",
      [](const Path& path, const std::vector<ColourClass>& classes) {
        check(write_colour_classes(path.string(), classes));
      },
      py::arg("path"), py::arg("classes"));
  m.def(
      "read_image",
      [](const Path& path) {
        ImageRGB8 image = unwrap(read_image_rgb8(path.string()));
        const Shape shape{image.height, image.width, 3};
        return owned_array<std::uint8_t>(std::move(image.pixels), shape);
      },
      py::arg("path"), "A PNG, JPEG or PPM -> uint8 (rows, columns, 3), RGB, row 0 the top.");
  m.def(
      "write_png",
      [](const Path& path, py::handle image) {
        if (!is_ndarray(image) || py::reinterpret_borrow<py::array>(image).ndim() != 3)
          bad_argument("image: expected a uint8 array of (rows, columns, 3)");
        const auto a = py::reinterpret_borrow<py::array>(image);
        auto checked = checked_array<std::uint8_t>(image, {a.shape(0), a.shape(1), 3}, "image",
                                                   "rows x columns x RGB");
        ImageRGB8 out(static_cast<std::uint32_t>(a.shape(1)),
                      static_cast<std::uint32_t>(a.shape(0)));
        out.pixels = copied<std::uint8_t>(checked);
        check(write_png(path.string(), out));
      },
      py::arg("path"), py::arg("image"));
  m.def(
      "read_depth_png16",
      [](const Path& path, double depth_scale) {
        DepthImage d = unwrap(read_depth_png16(path.string(), depth_scale));
        const Shape shape{d.height, d.width};
        return owned_array<float>(std::move(d.metres), shape);
      },
      py::arg("path"), py::arg("depth_scale"),
      "A 16-bit depth PNG -> float32 metres (rows, columns), NaN where 0; depth_scale is the "
      "calibration's counts per metre.");
  m.def(
      "read_depth_tiff",
      [](const Path& path) {
        DepthImage d = unwrap(read_depth_tiff(path.string()));
        const Shape shape{d.height, d.width};
        return owned_array<float>(std::move(d.metres), shape);
      },
      py::arg("path"), "A float32 range TIFF (ToF) -> float32 metres (rows, columns).");
}

void bind_mocap_files(py::module_& m) {
  const char* doc =
      " -> dict: labels (list of str), rate_hz, first_frame, times (float64, frames), positions "
      "(float64, frames x markers x 3, metres, NaN where a marker is unseen), units (as the file "
      "wrote them), notes (what the reader found and worked around).";
  m.def(
      "read_mocap", [](const Path& path) { return mocap_dict(unwrap(read_mocap(path.string()))); },
      py::arg("path"), (std::string("A .trc or .c3d trial (by extension)") + doc).c_str());
  m.def(
      "read_trc", [](const Path& path) { return mocap_dict(unwrap(read_trc(path.string()))); },
      py::arg("path"), (std::string("A Motion Analysis .trc trial") + doc).c_str());
  m.def(
      "read_c3d", [](const Path& path) { return mocap_dict(unwrap(read_c3d(path.string()))); },
      py::arg("path"), (std::string("A .c3d trial") + doc).c_str());
  m.def("write_mocap", &write_trial, py::arg("path"), py::arg("labels"), py::arg("positions"),
        py::arg("times"), py::arg("rate_hz"), py::arg("first_frame") = 1,
        "Writes a trial as .trc or .c3d (by extension): positions float64 (frames, labels, 3) in "
        "metres (NaN unseen), times float64 (frames,) increasing.");
}

}  // namespace

void bind_files(py::module_& m) {
  bind_map_files(m);
  bind_sensor_files(m);
  bind_mocap_files(m);
}

}  // namespace stepmap::python
