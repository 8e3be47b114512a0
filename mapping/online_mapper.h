#pragma once
// Frames as a robot's drivers hand them over, into a MapBuilder: each frame with its sensor's
// timestamp, the bytes as the driver gives them (an RGB8 image, a depth image in 16-bit counts
// with a scale, or ranges in metres), and either the sensor's pose or the pose history of the
// mocap body it rides on, fed with marker-fit poses as they arrive. update() applies the frames
// added since the last one.
//
// Guarantees:
//  - A frame is checked when it is added. An unknown sensor, a wrong pixel count, a scale that is
//    not positive, a non-finite or non-rigid pose, a timestamp that is not after the last one
//    added for its sensor, a time its body's pose history does not cover (never extrapolated),
//    or a sensor with `max_pending` frames already waiting, is refused with an error that names
//    it, and nothing changes: not the maps, not the frames waiting. The last-seen layers hold
//    frame indices, so a late, older frame could otherwise overwrite newer cells.
//  - The bytes are copied when added (the driver may reuse its buffer at once); memory is
//    bounded by max_pending frames a sensor.
//  - update() applies the waiting frames of every sensor in timestamp order: at most one frame of
//    each sensor goes into one MapFrame, so when no sensor has two frames waiting it is one
//    submit. Each MapFrame gets an index above every earlier one. A MapFrame the builder refuses
//    leaves the maps as they were (MapBuilder's promise); its frames are dropped and the error
//    returned, after the later ones are applied.
//  - One thread at a time, like the MapBuilder it drives.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/localize/pose_history.h"
#include "stepmap/mapping/map_builder.h"

namespace stepmap::mapping {

enum class SensorKind { Camera, Range };

struct SensorId {
  SensorKind kind = SensorKind::Camera;
  std::uint32_t index = 0;  // into MapSettings::cameras or ::ranges
};

class OnlineMapper {
 public:
  explicit OnlineMapper(std::unique_ptr<MapBuilder> builder, std::size_t max_pending = 4);

  // A mocap body whose poses the caller pushes as they arrive; returns its id.
  std::size_t add_body(const localize::PoseHistoryOptions& options = {});
  Status push_body_pose(std::size_t body, double t_mocap, const Pose& T_world_body);
  // The sensor rides on `body`: a frame added without a pose gets the body's pose at the frame's
  // time (with the history's clock offset) times T_body_sensor.
  Status mount(SensorId sensor, std::size_t body, const Pose& T_body_sensor);

  Status add_image(std::uint32_t camera, double t, const ImageRGB8View& rgb,
                   std::optional<Pose> T_world_sensor = std::nullopt);
  // 16-bit depth counts, row-major; 0: no return; metres = counts / counts_per_metre.
  Status add_depth(std::uint32_t range, double t, std::span<const std::uint16_t> counts,
                   double counts_per_metre, std::optional<Pose> T_world_sensor = std::nullopt);
  // Ranges (ToF) or Z-depths in metres, row-major; 0 or NaN: no return.
  Status add_ranges(std::uint32_t range, double t, std::span<const float> metres,
                    std::optional<Pose> T_world_sensor = std::nullopt);

  // Applies the waiting frames, with the robot's boxes at their time, and brings back `want`.
  Status update(const MapRequest& want = {}, std::span<const BodyBox> body = {});

  // The box of cells whose value the last update() changed, per layer it brought back: the
  // occupancy grid's cells on its grid, the heights' on theirs (NaN equal to NaN); against what
  // the previous update that brought that layer back gave, and the whole grid the first time.
  // Empty when nothing changed or the layer was not asked for. For a caller that keeps a copy
  // (a planner's terrain: FootstepPlanner::update_maps) and redoes only that.
  struct Changed {
    CellBox occupancy, heights;
  };
  const Changed& changed() const { return changed_; }

  std::size_t pending() const { return waiting_.size(); }
  std::size_t dropped() const { return dropped_; }  // frames a refused MapFrame took with it
  const MapOutputs& outputs() const { return builder_->outputs(); }
  MapBuilder& builder() { return *builder_; }

 private:
  struct Waiting {
    SensorId sensor;
    double t = 0;
    Pose T_world_sensor;
    ImageRGB8 image;            // cameras
    std::vector<float> metres;  // range sensors
  };
  struct Mount {
    std::optional<std::size_t> body;
    Pose T_body_sensor = Pose::Identity();
    std::optional<double> last_t;  // the last frame added
  };

  Mount* mount_of(SensorId sensor);
  // The frame's pose (given, or from its mount's body) after the checks every frame passes.
  Result<Pose> admit(SensorId sensor, double t, const std::optional<Pose>& given);
  void enqueue(Waiting w);
  void note_changes(const MapRequest& want);

  std::unique_ptr<MapBuilder> builder_;
  std::size_t max_pending_;
  std::vector<localize::PoseHistory> bodies_;
  std::vector<Mount> cameras_, ranges_;
  std::vector<Waiting> waiting_;  // in the order added
  std::uint32_t next_index_ = 1;
  std::size_t dropped_ = 0;
  Changed changed_;
  std::optional<std::vector<std::int8_t>> last_occupancy_;
  std::optional<std::vector<float>> last_heights_;
};

}  // namespace stepmap::mapping
