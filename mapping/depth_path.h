#pragma once
// The depth path of a MapBuilder (mapping/map_builder.h), assembled once: each range sensor's
// frame to world points (offset mask, validity, flying pixels, steep surfaces, the robot's own
// body) and a per-frame height grid (the scatter-max), merged into the global height map; its
// median filter when heights are asked for. Two implementations with one meaning: VulkanDepthPath
// records the kernels of kernels/ into the caller's frame (the map stays on the device);
// ReferenceDepthPath runs the scalar oracles of reference/ on the host. Both refuse a bad frame
// before the map changes.
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/kernels/depth_points.h"
#include "stepmap/kernels/device_height_map.h"
#include "stepmap/kernels/median_heights.h"
#include "stepmap/kernels/merge_heights.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/reference/median_heights.h"
#include "stepmap/reference/merge_heights.h"
#include "stepmap/runtime/frame.h"

namespace stepmap::mapping {

class VulkanDepthPath {
 public:
  // `settings` as checked_settings returns them, with at least one range sensor.
  static Result<std::unique_ptr<VulkanDepthPath>> create(const vk::Context& ctx,
                                                         const MapSettings& settings);
  // Unknown heights, zero counts, never seen.
  Status record_clear(vk::FrameRecorder& rec);
  // Per range frame: points with the scatter-max fused into their dispatch, the merge, and the
  // points' download when `want.points`.
  Status record(vk::FrameRecorder& rec, const MapFrame& frame, const MapRequest& want);
  // The heights: the median and its download, or the merged map's download.
  Status record_download(vk::FrameRecorder& rec, const MapRequest& want);
  // After the submit; `frame` names the sensors whose points came back.
  void read(const MapRequest& want, const MapFrame* frame, MapOutputs& out);

 private:
  VulkanDepthPath() = default;
  struct Sensor {
    std::optional<kernels::DepthPointsKernel> points;
    std::optional<kernels::ScatterMaxKernel> scatter;  // the sensor's own frame grid
    std::optional<kernels::MergeHeightsKernel> merge;
  };
  MapSettings settings_;
  std::vector<std::unique_ptr<Sensor>> sensors_;
  std::optional<kernels::DeviceHeightMap> map_;
  std::optional<kernels::MedianHeightsKernel> median_;
};

class ReferenceDepthPath {
 public:
  explicit ReferenceDepthPath(const MapSettings& settings);
  // Refuses what the kernels refuse (a bad pose), before anything changes.
  Status check(const MapFrame& frame) const;
  // Merges every range frame; cannot fail once check() passed.
  void apply(const MapFrame& frame);
  void read(const MapRequest& want, const MapFrame* frame, MapOutputs& out) const;

 private:
  MapSettings settings_;
  std::vector<std::vector<std::array<float, 4>>> rays_;    // per sensor
  std::vector<std::vector<std::array<float, 4>>> points_;  // per sensor, its last frame's
  reference::HeightLayers layers_;
  // The per-frame grid, kept between frames so that a frame allocates nothing.
  std::vector<std::uint32_t> frame_heights_, frame_counts_;
};

}  // namespace stepmap::mapping
