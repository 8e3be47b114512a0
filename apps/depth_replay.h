#pragma once
// The stages of `stepmap map depth`: the depth frames from a recording or a TUM RGB-D dataset,
// the range sensor's settings (the ToF's offset mask and its interval, the point filters), and
// the frames replayed into a MapBuilder (a bad frame skipped, a lost device the end) with the
// world points appended to a PLY. Errors go to standard error; the stages give the command's exit
// code (apps/exit_codes.h; kExitOk: go on).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "stepmap/apps/map_depth.h"
#include "stepmap/apps/replay_frame.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/point_cloud.h"
#include "stepmap/localize/sensor_frames.h"
#include "stepmap/mapping/map_builder.h"

namespace stepmap::apps {

// What the mapping loop needs, from either source: per frame its range file, where the sensor
// was and the robot's body (apps/sensor_frames.h), or why either is unknown.
struct DepthSource {
  CameraCalibration calibration;
  std::filesystem::path calibration_dir;  // where the offset mask lies
  bool tof = false;
  std::vector<localize::SensorFrame> frames;
};

// From `--recording` (its depth or ToF sensor on a mocap body) or `--tum`.
Result<DepthSource> depth_source(const MapDepthOptions& o);

// The range sensor of `source` with the options' interval and filters, the offset mask applied.
int depth_range_sensor(const MapDepthOptions& o, const DepthSource& source,
                       mapping::RangeSensor& range);

// Every frame into `maps` (its points into `ply` when given), then the height map read back:
// kExitEnvironment when the device was lost, a PLY write or the readback failed.
int replay_depth_frames(const DepthSource& source, mapping::MapBuilder& maps, PlyWriter* ply,
                        ReplayCount& count);

}  // namespace stepmap::apps
