// A recording's sensor, frame by frame, for Python: localize::sensor_frames, which `stepmap map
// depth`, `stepmap map camera` and examples/online_mapping replay through the mapping API. Feeding
// its frames to a MapBuilder with the same settings gives those commands' maps.
//
// Guarantees: the poses and body boxes are the library's own values (no conversion but to
// float64 4x4 arrays and BodyBox objects, which update() takes back unchanged); a frame whose pose
// or body is unknown says why instead. Errors opening the recording raise stepmap.Error.
#include <string>
#include <vector>

#include "bindings.h"
#include "stepmap/core/recording.h"
#include "stepmap/localize/sensor_frames.h"

namespace stepmap::python {

namespace {

py::dict frame_dict(const localize::SensorFrame& f) {
  py::dict d;
  d["index"] = f.index;
  d["stamp"] = f.stamp;
  d["file"] = f.file;
  const bool posed = f.T_world_sensor.ok();
  d["pose"] = posed ? py::object(pose_array(*f.T_world_sensor)) : py::object(py::none());
  d["pose_error"] =
      posed ? py::object(py::none()) : py::object(py::str(f.T_world_sensor.message()));
  const bool bodied = f.body.ok();
  d["body"] = bodied ? py::cast(*f.body) : py::object(py::none());
  d["body_error"] = bodied ? py::object(py::none()) : py::object(py::str(f.body.message()));
  return d;
}

std::vector<std::string> kinds_of(py::handle kinds) {
  if (py::isinstance<py::str>(kinds)) return {kinds.cast<std::string>()};
  try {
    return kinds.cast<std::vector<std::string>>();
  } catch (const py::cast_error&) {
    bad_argument("kinds: expected a sensor kind or a list of them, got " + type_name(kinds));
  }
}

py::dict sensor_frames(const Path& folder, const std::string& sensor, py::handle kinds,
                       py::handle robot, double offset_s) {
  localize::SensorFramesOptions o;
  o.sensor = sensor;
  o.kinds = kinds_of(kinds);
  o.offset_s = offset_s;
  if (!robot.is_none()) o.robot = robot_from(robot);
  auto found = [&] {
    py::gil_scoped_release release;
    auto recording = open_recording(folder.string());
    if (!recording) return Result<localize::SensorFrames>(recording.error());
    return localize::sensor_frames(*recording, o);
  }();
  const localize::SensorFrames sf = unwrap(std::move(found));
  py::dict out;
  out["sensor"] =
      py::dict(py::arg("name") = sf.sensor.name, py::arg("kind") = sf.sensor.kind,
               py::arg("calibration") = sf.sensor.calibration, py::arg("body") = sf.sensor.body);
  out["calibration"] = sf.calibration;
  out["calibration_dir"] = sf.calibration_dir.string();
  out["has_robot_body"] = sf.has_robot_body;
  out["T_body_sensor"] = pose_array(sf.T_body_sensor);
  py::list frames;
  for (const auto& f : sf.frames) frames.append(frame_dict(f));
  out["frames"] = frames;
  return out;
}

}  // namespace

void bind_recording(py::module_& m) {
  m.def("sensor_frames", &sensor_frames, py::arg("recording"), py::arg("sensor") = "",
        py::arg("kinds") = std::vector<std::string>{"tof", "depth"}, py::arg("robot") = "hrp2",
        py::arg("offset_s") = 0.0,
        "A recording's sensor frame by frame, as `stepmap map depth` replays it.\n"
        "  sensor: its name (empty: the first of `kinds`); kinds: 'camera', 'tof', 'depth'\n"
        "  robot: the robot whose boxes each frame carries (None: no boxes)\n"
        "  offset_s: the sensor-to-mocap clock offset\n"
        "-> dict: sensor (name, kind, calibration, body), calibration (Calibration), "
        "calibration_dir, has_robot_body, T_body_sensor (4x4), frames: a list of dicts with "
        "index, stamp, file (a path), pose (T_world_sensor 4x4, or None and pose_error), body "
        "(a list of BodyBox, or None and body_error).");
}

}  // namespace stepmap::python
