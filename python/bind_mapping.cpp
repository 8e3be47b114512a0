// The mapping API for Python: MapBuilder on the `vulkan` or `reference` backend, its sensors
// (CameraSensor, RangeSensor) and the robot's own body boxes (BodyBox).
//
// Guarantees:
//  - update() checks every argument before the library sees any: a NumPy array's dtype, its shape
//    against the sensor's calibration, C-contiguity and alignment, each pose's rigidity, each
//    sensor index and body box (ValueError naming the argument). What the library refuses raises
//    stepmap.Error with its message. Either way the maps are bit-identical to what they were.
//  - The layer properties (heights, occupancy, mosaic, mosaic_last_seen, segments, obstacles) are
//    read-only NumPy views of host buffers that the MapBuilder object owns and that keep it alive:
//    a read never copies, two reads share memory, and every later update() or fetch() that brings
//    that layer back overwrites the viewed data in place (numpy.array(b.heights) keeps a
//    snapshot). The buffers are filled from MapOutputs after each successful call that asked for
//    the layer, one memcpy each: the library replaces MapOutputs' vectors on every read rather
//    than writing into them, so an array viewing them directly would dangle after the next call.
//  - update() and fetch() release the GIL; one builder runs one of them at a time.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bindings.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/mapping/map_builder.h"

namespace stepmap::python {

namespace {

using mapping::MapRequest;

// The host copies of the layers that Python views (see the header).
class PyMapBuilder {
 public:
  explicit PyMapBuilder(std::unique_ptr<mapping::MapBuilder> builder)
      : builder_(std::move(builder)) {
    const mapping::MapOutputs& out = builder_->outputs();
    heights = out.heights.height;
    occupancy = out.occupancy.cells;
    rgba = out.mosaic.rgba;
    last_seen = out.mosaic.last_seen;
    segments.assign(grid().cell_count(), 0);
    obstacles.assign(grid().cell_count(), 0);
  }

  const mapping::MapBuilder& builder() const { return *builder_; }
  const GridSpec& grid() const { return builder_->outputs().heights.grid; }
  const GridSpec& occupancy_grid() const { return builder_->outputs().occupancy.grid; }

  // Call without the GIL.
  Status update(const mapping::MapFrame& frame, const MapRequest& want) {
    std::lock_guard lock(mutex_);
    Status s = builder_->update(frame, want);
    if (s) mirror(want);
    return s;
  }
  Status fetch(const MapRequest& want) {
    std::lock_guard lock(mutex_);
    Status s = builder_->fetch(want);
    if (s) mirror(want);
    return s;
  }
  // The last update's world points per range sensor, copied (they change size frame to frame).
  py::list points() {
    std::lock_guard lock(mutex_);
    py::list out;
    for (auto pts : builder_->outputs().points) {
      const Shape shape{static_cast<py::ssize_t>(pts.size()), 4};
      out.append(owned_array<float>(std::move(pts), shape));
    }
    return out;
  }

  std::vector<float> heights;
  std::vector<std::int8_t> occupancy;
  std::vector<std::uint32_t> rgba, last_seen, segments;
  std::vector<std::uint8_t> obstacles;

 private:
  template <class T>
  static void refill(std::vector<T>& dst, const std::vector<T>& src, const char* layer) {
    if (src.empty()) return;  // a layer this builder does not make (no camera path)
    if (src.size() != dst.size())
      throw StepmapError(std::string("the ") + layer + " layer came back with " +
                         std::to_string(src.size()) + " cells, not " + std::to_string(dst.size()));
    std::copy(src.begin(), src.end(), dst.begin());
  }
  void mirror(const MapRequest& want) {
    const mapping::MapOutputs& out = builder_->outputs();
    if (want.heights) refill(heights, out.heights.height, "height");
    if (want.occupancy) refill(occupancy, out.occupancy.cells, "occupancy");
    if (want.mosaic) refill(rgba, out.mosaic.rgba, "mosaic");
    if (want.mosaic) refill(last_seen, out.mosaic.last_seen, "mosaic's last-seen");
    if (want.segments) refill(segments, out.segments, "segment");
    if (want.obstacles && !out.obstacle_words.empty()) {
      const auto cells = mapping::obstacle_cells(out.obstacle_words, grid());
      std::vector<std::uint8_t> bytes(cells.begin(), cells.end());
      refill(obstacles, bytes, "obstacle");
    }
  }

  std::unique_ptr<mapping::MapBuilder> builder_;
  std::mutex mutex_;
};

// What update() hands the library, and the Python objects it views.
struct FrameInputs {
  std::vector<py::object> keep;
  std::vector<std::vector<float>> converted;  // uint16 counts in metres
  std::vector<mapping::CameraInput> images;
  std::vector<mapping::RangeInput> ranges;
  std::vector<BodyBox> body;
};

std::vector<py::object> items_of(py::handle obj, const std::string& name) {
  std::vector<py::object> out;
  if (obj.is_none()) return out;
  if (py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj) || is_ndarray(obj) ||
      !PySequence_Check(obj.ptr()))
    bad_argument(name + ": expected a list, got " + type_name(obj));
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  for (std::size_t i = 0; i < seq.size(); ++i) out.push_back(py::object(seq[i]));
  return out;
}

// An integer in [0, limit); ValueError with `out_of_range` else.
std::uint32_t index_of(py::handle obj, unsigned long long limit, const std::string& name,
                       const std::string& out_of_range) {
  if (py::isinstance<py::bool_>(obj) || !PyIndex_Check(obj.ptr()))
    bad_argument(name + ": expected an integer, got " + type_name(obj));
  auto i = py::reinterpret_steal<py::int_>(PyNumber_Index(obj.ptr()));
  if (!i) throw py::error_already_set();
  if (i < py::int_(0) || i >= py::int_(limit))
    bad_argument(name + ": " + std::string(py::str(i)) + " " + out_of_range);
  return i.cast<std::uint32_t>();
}

struct Item {
  std::uint32_t sensor = 0;
  py::object array;
  Pose pose;
};

Item item_of(py::handle obj, const std::string& name, std::size_t sensors, const char* kind) {
  if (py::isinstance<py::str>(obj) || is_ndarray(obj) || !PySequence_Check(obj.ptr()) ||
      py::len(obj) != 3)
    bad_argument(name + ": expected a (sensor, array, pose) tuple, got " + type_name(obj));
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  const py::object sensor = seq[0], pose = seq[2];
  Item it;
  it.sensor = index_of(sensor, sensors, name + " sensor",
                       "is not set up (the builder has " + std::to_string(sensors) + " " + kind +
                           (sensors == 1 ? "" : "s") + ")");
  it.array = seq[1];
  it.pose = to_pose(pose, name + " pose");
  return it;
}

void add_image(FrameInputs& in, const Item& it, const mapping::CameraSensor& sensor,
               const std::string& name) {
  const CameraModel& c = sensor.camera;
  const auto a = checked_array<std::uint8_t>(
      it.array, {c.height, c.width, 3}, name + " image",
      "camera " + std::to_string(it.sensor) + "'s calibration: rows x columns x RGB");
  const std::span<const std::uint8_t> pixels(static_cast<const std::uint8_t*>(a.data()),
                                             static_cast<std::size_t>(a.size()));
  in.images.push_back({it.sensor, ImageRGB8View(c.width, c.height, pixels), it.pose});
  in.keep.push_back(a);
}

void add_range(FrameInputs& in, const Item& it, const mapping::RangeSensor& sensor,
               double depth_scale, const std::string& name) {
  const CameraModel& c = sensor.camera;
  const Shape shape{c.height, c.width};
  const std::string what =
      "range sensor " + std::to_string(it.sensor) + "'s calibration: rows x columns";
  const std::string label = name + " depth";
  if (!is_ndarray(it.array))
    bad_argument(label + ": expected a NumPy array, got " + type_name(it.array));
  const auto raw = py::reinterpret_borrow<py::array>(it.array);
  if (has_dtype<std::uint16_t>(raw)) {
    if (!(depth_scale > 0) || !std::isfinite(depth_scale))
      bad_argument(label + ": uint16 depth counts need depth_scale > 0 (counts per metre)");
    const auto a = checked_array<std::uint16_t>(raw, shape, label, what);
    const auto* counts = static_cast<const std::uint16_t*>(a.data());
    std::vector<float> metres(static_cast<std::size_t>(a.size()));
    for (std::size_t p = 0; p < metres.size(); ++p)  // as read_depth_png16 converts them
      metres[p] = counts[p] == 0 ? std::numeric_limits<float>::quiet_NaN()
                                 : static_cast<float>(counts[p] / depth_scale);
    in.converted.push_back(std::move(metres));
    in.ranges.push_back({it.sensor, in.converted.back(), it.pose});
    return;
  }
  if (!has_dtype<float>(raw))
    bad_argument(label + ": dtype " + std::string(py::str(raw.dtype())) +
                 ", expected float32 (metres) or uint16 (counts, with depth_scale)");
  const auto a = checked_array<float>(raw, shape, label, what);
  const std::span<const float> metres(static_cast<const float*>(a.data()),
                                      static_cast<std::size_t>(a.size()));
  in.ranges.push_back({it.sensor, metres, it.pose});
  in.keep.push_back(a);
}

FrameInputs frame_inputs(const mapping::MapSettings& s, py::handle images, py::handle ranges,
                         py::handle body, double depth_scale) {
  FrameInputs in;
  const auto image_items = items_of(images, "images");
  const auto range_items = items_of(ranges, "ranges");
  in.converted.reserve(range_items.size());  // the spans stay put
  for (std::size_t k = 0; k < image_items.size(); ++k) {
    const std::string name = "images[" + std::to_string(k) + "]";
    const Item it = item_of(image_items[k], name, s.cameras.size(), "camera");
    add_image(in, it, s.cameras[it.sensor], name);
  }
  for (std::size_t k = 0; k < range_items.size(); ++k) {
    const std::string name = "ranges[" + std::to_string(k) + "]";
    const Item it = item_of(range_items[k], name, s.ranges.size(), "range sensor");
    add_range(in, it, s.ranges[it.sensor], depth_scale, name);
  }
  const auto boxes = items_of(body, "body");
  if (boxes.size() > mapping::kMaxBodyBoxes)
    bad_argument("body: " + std::to_string(boxes.size()) + " boxes, at most " +
                 std::to_string(mapping::kMaxBodyBoxes));
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    if (!py::isinstance<BodyBox>(boxes[k]))
      bad_argument("body[" + std::to_string(k) + "]: expected a BodyBox, got " +
                   type_name(boxes[k]));
    in.body.push_back(boxes[k].cast<BodyBox>());
  }
  return in;
}

void raise_unless(const Status& s, const PyMapBuilder& b) {
  if (s) return;
  throw StepmapError(s.message() +
                     (b.builder().device_lost()
                          ? " (the device is lost: every later update and fetch fails)"
                          : ""));
}

void update(PyMapBuilder& self, py::handle index, py::handle images, py::handle ranges,
            py::handle body, double depth_scale, const MapRequest& want) {
  mapping::MapFrame frame;
  frame.index = index_of(index, 1ull << 32, "index", "is not a 32-bit frame index");
  FrameInputs in = frame_inputs(self.builder().settings(), images, ranges, body, depth_scale);
  frame.body = in.body;
  frame.images = in.images;
  frame.ranges = in.ranges;
  Status s;
  {
    py::gil_scoped_release release;
    s = self.update(frame, want);
  }
  raise_unless(s, self);
}

py::dict stats_dict(const vk::FrameStats& f) {
  py::dict d;
  py::list dispatches;
  for (const auto& t : f.dispatches) dispatches.append(py::make_tuple(t.label, t.gpu_ms));
  d["dispatches"] = dispatches;
  d["has_gpu_times"] = f.has_gpu_times;
  d["gpu_ms"] = f.gpu_ms;
  d["bytes_host_to_device"] = f.bytes_host_to_device;
  d["bytes_device_to_host"] = f.bytes_device_to_host;
  d["bytes_through_staging"] = f.bytes_through_staging;
  d["transfer_copies"] = f.transfer_copies;
  return d;
}

std::unique_ptr<PyMapBuilder> make_builder(
    const std::string& backend, const GridSpec& grid, std::vector<mapping::CameraSensor> cameras,
    std::vector<mapping::RangeSensor> ranges, std::vector<ColourClass> classes,
    std::optional<GridSpec> occupancy_grid, std::uint32_t open_x, std::uint32_t open_y,
    bool cumulative, std::uint32_t median_radius, std::uint32_t median_min_known,
    std::string device, bool validate) {
  mapping::MapSettings s;
  s.grid = grid;
  if (occupancy_grid) s.occupancy_grid = *occupancy_grid;
  s.classes = std::move(classes);
  s.cameras = std::move(cameras);
  s.ranges = std::move(ranges);
  s.open_x = open_x;
  s.open_y = open_y;
  s.cumulative = cumulative;
  s.median_radius = median_radius;
  s.median_min_known = median_min_known;
  s.device = std::move(device);
  s.validate = validate;
  auto made = [&] {
    py::gil_scoped_release release;
    return mapping::create_map_builder(backend, s);
  }();
  return std::make_unique<PyMapBuilder>(unwrap(std::move(made)));
}

MapRequest request(bool occupancy, bool obstacles, bool segments, bool heights, bool mosaic,
                   bool points) {
  return MapRequest{occupancy, obstacles, segments, heights, mosaic, points};
}

// A layer's read-only view, kept alive by (and keeping alive) the MapBuilder object.
template <class T>
py::array layer(py::object self, std::vector<T> PyMapBuilder::*member, bool occupancy) {
  const PyMapBuilder& b = self.cast<const PyMapBuilder&>();
  return view_array((b.*member).data(), grid_shape(occupancy ? b.occupancy_grid() : b.grid()),
                    self);
}

py::array mosaic_view(py::object self) {
  const PyMapBuilder& b = self.cast<const PyMapBuilder&>();
  Shape shape = grid_shape(b.grid());
  shape.push_back(4);
  if constexpr (std::endian::native == std::endian::little) {
    return view_array(reinterpret_cast<const std::uint8_t*>(b.rgba.data()), shape, self);
  } else {  // R is the low byte of each word: a copy in byte order
    std::vector<std::uint8_t> bytes(b.rgba.size() * 4);
    for (std::size_t c = 0; c < b.rgba.size(); ++c)
      for (int k = 0; k < 4; ++k) bytes[4 * c + k] = channel_of(b.rgba[c], k);
    return owned_array<std::uint8_t>(std::move(bytes), shape);
  }
}

void bind_layers(py::class_<PyMapBuilder>& cls);

void bind_builder(py::module_& m) {
  const char* doc =
      "Builds the floor maps from frames of colour cameras (mosaic, occupancy) and range "
      "sensors (heights), on backend 'vulkan' or 'reference' (the host oracles; the same maps).\n"
      "Layer properties are read-only views that every later update()/fetch() bringing that "
      "layer back overwrites in place; copy them to keep a snapshot.";
  py::class_<PyMapBuilder> cls(m, "MapBuilder", doc);
  cls.def(py::init(&make_builder), py::arg("backend"), py::arg("grid"),
          py::arg("cameras") = std::vector<mapping::CameraSensor>{},
          py::arg("ranges") = std::vector<mapping::RangeSensor>{},
          py::arg("classes") = std::vector<ColourClass>{}, py::arg("occupancy_grid") = py::none(),
          py::arg("open_x") = 3u, py::arg("open_y") = 3u, py::arg("cumulative") = false,
          py::arg("median_radius") = 1u, py::arg("median_min_known") = 5u, py::arg("device") = "",
          py::arg("validate") = false,
          "cameras: CameraSensor or Camera; ranges: RangeSensor; classes: ColourClass. "
          "stepmap.Error when the library refuses the settings or has no Vulkan device.")
      .def(
          "update",
          [](PyMapBuilder& self, py::handle index, py::handle images, py::handle ranges,
             py::handle body, double depth_scale, bool occupancy, bool obstacles, bool segments,
             bool heights, bool mosaic, bool points) {
            update(self, index, images, ranges, body, depth_scale,
                   request(occupancy, obstacles, segments, heights, mosaic, points));
          },
          py::arg("index"), py::arg("images") = py::none(), py::arg("ranges") = py::none(),
          py::arg("body") = py::none(), py::arg("depth_scale") = 0.0, py::arg("occupancy") = false,
          py::arg("obstacles") = false, py::arg("segments") = false, py::arg("heights") = false,
          py::arg("mosaic") = false, py::arg("points") = false,
          "Takes one frame, all of it or none.\n"
          "  index: the frame's number (0 .. 2**32-2)\n"
          "  images: [(camera, uint8 (rows, cols, 3) RGB, T_world_camera 4x4)]\n"
          "  ranges: [(sensor, float32 (rows, cols) metres | uint16 counts, T_world_sensor)]; "
          "0 or NaN: no return\n"
          "  body: [BodyBox], the robot's own boxes (at most 32)\n"
          "  depth_scale: counts per metre of uint16 depth\n"
          "  occupancy ... points: the layers to bring back after the frame.\n"
          "ValueError for a malformed argument, stepmap.Error when the library refuses the "
          "frame; the maps are unchanged either way.")
      .def(
          "fetch",
          [](PyMapBuilder& self, bool occupancy, bool obstacles, bool segments, bool heights,
             bool mosaic) {
            Status s;
            {
              py::gil_scoped_release release;
              s = self.fetch(request(occupancy, obstacles, segments, heights, mosaic, false));
            }
            raise_unless(s, self);
          },
          py::arg("occupancy") = false, py::arg("obstacles") = false, py::arg("segments") = false,
          py::arg("heights") = true, py::arg("mosaic") = false,
          "Brings the named layers back without a frame.");
  bind_layers(cls);
}

void bind_layers(py::class_<PyMapBuilder>& cls) {
  cls.def_property_readonly(
         "heights", [](py::object s) { return layer(s, &PyMapBuilder::heights, false); },
         "float32 (rows, cols) metres, NaN unknown, median-filtered as set")
      .def_property_readonly(
          "occupancy", [](py::object s) { return layer(s, &PyMapBuilder::occupancy, true); },
          "int8 on occupancy_grid: 0 free, 100 occupied, -1 unknown")
      .def_property_readonly(
          "segments", [](py::object s) { return layer(s, &PyMapBuilder::segments, false); },
          "uint32 segment label per cell (STEPMAP_SEGMENT_*)")
      .def_property_readonly(
          "obstacles", [](py::object s) { return layer(s, &PyMapBuilder::obstacles, false); },
          "uint8 0/1: the opened obstacle mask")
      .def_property_readonly(
          "mosaic_last_seen",
          [](py::object s) { return layer(s, &PyMapBuilder::last_seen, false); },
          "uint32 frame index that last wrote a cell, 2**32-1 never")
      .def_property_readonly("mosaic", &mosaic_view, "uint8 (rows, cols, 4) RGBA, A=255 seen")
      .def_property_readonly("points", &PyMapBuilder::points,
                             "the last update's world points per range sensor, float32 (N, 4) "
                             "x, y, z, 1 (all 0: no point); copies")
      .def_property_readonly("grid", &PyMapBuilder::grid)
      .def_property_readonly("occupancy_grid", &PyMapBuilder::occupancy_grid)
      .def_property_readonly("label", [](const PyMapBuilder& b) { return b.builder().label(); })
      .def_property_readonly("device_lost",
                             [](const PyMapBuilder& b) { return b.builder().device_lost(); })
      .def_property_readonly("validation_errors",
                             [](const PyMapBuilder& b) { return b.builder().validation_errors(); })
      .def_property_readonly("traffic",
                             [](const PyMapBuilder& b) {
                               const auto t = b.builder().traffic();
                               return py::dict(py::arg("bytes_up") = t.bytes_up,
                                               py::arg("bytes_down") = t.bytes_down);
                             })
      .def_property_readonly(
          "last_frame", [](const PyMapBuilder& b) { return stats_dict(b.builder().last_frame()); });
}

BodyBox make_box(py::handle pose, const std::array<double, 3>& size, bool marker) {
  BodyBox b;
  b.T_world_box = to_pose(pose, "pose");
  b.size = Eigen::Vector3d(size[0], size[1], size[2]);
  if (!(b.size.allFinite() && b.size.minCoeff() >= 0))
    bad_argument("size: a box's size must be finite and non-negative");
  b.marker = marker;
  return b;
}

void bind_sensors(py::module_& m) {
  py::class_<BodyBox>(m, "BodyBox", "One of the robot's own boxes: its centre pose and size.")
      .def(py::init(&make_box), py::arg("pose"), py::arg("size"), py::arg("marker") = false)
      .def_property_readonly("pose", [](const BodyBox& b) { return pose_array(b.T_world_box); })
      .def_property_readonly(
          "size",
          [](const BodyBox& b) { return py::make_tuple(b.size.x(), b.size.y(), b.size.z()); })
      .def_readonly("marker", &BodyBox::marker);
  py::class_<mapping::CameraSensor>(m, "CameraSensor", "A colour camera that sees the floor.")
      .def(py::init([](const CameraModel& c, float margin) {
             return mapping::CameraSensor{c, margin};
           }),
           py::arg("camera"), py::arg("body_margin") = 0.03f)
      .def_readwrite("camera", &mapping::CameraSensor::camera)
      .def_readwrite("body_margin", &mapping::CameraSensor::body_margin);
  py::implicitly_convertible<CameraModel, mapping::CameraSensor>();
  using R = mapping::RangeSensor;
  py::class_<R>(m, "RangeSensor", "A ToF (radial=True) or Z-depth camera and its point filters.")
      .def(py::init([](const CameraModel& c, bool radial, float near, float far, float flying_jump,
                       float steep_cos, float body_margin) {
             R r;
             r.camera = c;
             r.radial = radial;
             r.near = near;
             r.far = far;
             r.filters = PointFilters{flying_jump, steep_cos, body_margin};
             return r;
           }),
           py::arg("camera"), py::arg("radial") = false, py::arg("near") = 0.3f,
           py::arg("far") = 7.5f, py::arg("flying_jump") = 0.0f, py::arg("steep_cos") = 0.0f,
           py::arg("body_margin") = 0.03f)
      .def_readwrite("camera", &R::camera)
      .def_readwrite("radial", &R::radial)
      .def_readwrite("near", &R::near)
      .def_readwrite("far", &R::far)
      .def_property(
          "flying_jump", [](const R& r) { return r.filters.flying_jump; },
          [](R& r, float v) { r.filters.flying_jump = v; })
      .def_property(
          "steep_cos", [](const R& r) { return r.filters.steep_cos; },
          [](R& r, float v) { r.filters.steep_cos = v; })
      .def_property(
          "body_margin", [](const R& r) { return r.filters.body_margin; },
          [](R& r, float v) { r.filters.body_margin = v; })
      .def_property(
          "offsets",
          [](const R& r) -> py::object {
            if (r.offsets.empty()) return py::none();
            return owned_array<float>(std::vector<float>(r.offsets),
                                      Shape{r.camera.height, r.camera.width});
          },
          [](R& r, py::handle v) {
            if (v.is_none()) {
              r.offsets.clear();
              return;
            }
            const auto a = checked_array<float>(v, {r.camera.height, r.camera.width}, "offsets",
                                                "the camera's rows x columns");
            const auto* p = static_cast<const float*>(a.data());
            r.offsets.assign(p, p + a.size());
          },
          "per-pixel range offsets, float32 (rows, cols), or None");
}

}  // namespace

void bind_mapping(py::module_& m) {
  bind_sensors(m);
  bind_builder(m);
}

}  // namespace stepmap::python
