#pragma once
// The stages of `stepmap map camera` over a recording: the head camera's clock offset estimated
// from its own frames, the frames replayed into a MapBuilder (a bad frame skipped, a lost device
// the end), and the maps written. Each reports its errors on standard error and gives the
// command's exit code (apps/exit_codes.h; kExitOk: go on).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "stepmap/apps/map_camera.h"
#include "stepmap/apps/replay_frame.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/localize/clock_offset.h"
#include "stepmap/localize/sensor_frames.h"
#include "stepmap/mapping/map_builder.h"

namespace stepmap::apps {

struct ClockOffsetRun {
  localize::ClockOffsetEstimate estimate;
  localize::SmoothingWindows smoothing;
};
// `--time-offset auto`: the offset that makes the frames agree on the floor, on the head track
// smoothed by cross-validated windows; what stands on the floor (`--height`) left out.
int estimate_time_offset(const MapCameraOptions& o, const localize::SensorFrames& sensor,
                         ClockOffsetRun& run);

// Every frame of `sensor` into `maps`, then the maps read back: kExitUsage when no frame could be
// mapped (each bad frame said why), kExitEnvironment when the device was lost or the readback
// failed.
int replay_camera_frames(const localize::SensorFrames& sensor, mapping::MapBuilder& maps,
                         ReplayCount& count);

// mosaic.png, obstacles.png, segments.png, occupancy.yaml, blobs.json and, with an estimate,
// clock_offset.json into `out`; `blob_count` the blobs found.
Status write_camera_maps(const std::string& out, const mapping::MapOutputs& maps,
                         const GridSpec& grid, const std::vector<ColourClass>& classes,
                         const ClockOffsetRun* offset, std::uint32_t& blob_count);

}  // namespace stepmap::apps
