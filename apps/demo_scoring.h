#pragma once
// The demo's map accuracy against the simulator's truth: a frame's maps against the world of that
// instant, over what its sensors saw, and the worst and pooled figures over the scored frames.
// Scoring only: nothing in the loop reads it.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "stepmap/core/grid_spec.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/sim/tracer.h"

namespace stepmap::apps {

// Where the sensors were at the last frame, and the robot's true body then, for the scoring.
struct LastView {
  std::uint32_t frame = 0;
  double t = 0;
  Pose T_world_camera = Pose::Identity(), T_world_depth = Pose::Identity();
  std::vector<BodyBox> body;
};

struct MapScore {
  std::uint32_t frame = 0;
  double height_rmse = 0, height_coverage = 0, obstacle_iou = 0, camera_coverage = 0;
  std::size_t height_cells = 0, camera_cells = 0, obstacle_cells = 0, obstacle_common = 0;
  double height_sq_sum = 0;
};

// The camera's obstacles against the truth's floor patches over the camera's view (less its
// edge and what the robot's body hides, and 10 cm from solids), the heights against the truth
// over what the depth sensor saw within `depth_far`.
MapScore score_maps(const sim::TracedScene& world, const GridSpec& grid,
                    const sim::CameraRays& camera_rays, const sim::CameraRays& depth_rays,
                    const LastView& view, const OccupancyGrid& camera_map, const HeightMap& heights,
                    double depth_far);

// Over the scored frames: the worst frame's figures (the largest height error, the smallest IoU
// among frames with at least 50 obstacle cells in view) and all frames pooled.
struct ScoreSummary {
  double height_rmse = 0, obstacle_iou = 1, height_coverage = 1, camera_coverage = 1;
  std::size_t height_cells = 0, iou_frames = 0, frames = 0;
  double pooled_height_rmse = 0, pooled_iou = 1;
  nlohmann::json frames_json = nlohmann::json::array();
};
ScoreSummary summarize_scores(const std::vector<MapScore>& scores);

}  // namespace stepmap::apps
