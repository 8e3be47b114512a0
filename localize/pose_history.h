#pragma once
// The last N mocap poses of one body, queried at sensor timestamps: the sensor's clock plus a
// fixed offset gives mocap time (t_mocap = t_sensor + sensor_to_mocap_offset_s, which folds in
// the mocap system's latency); the pose there is interpolated between the two bracketing frames
// (linear in position, slerp in rotation). A time outside the history, or inside a gap longer than
// the allowed one (the body was occluded), is an error, never an extrapolation.
#include <cstddef>
#include <deque>

#include "core/pose.h"
#include "core/result.h"

namespace stepmap::localize {

struct PoseHistoryOptions {
  std::size_t capacity = 100;             // frames kept (the oldest are dropped)
  double sensor_to_mocap_offset_s = 0.0;  // added to sensor timestamps
  double max_gap_s = 0.05;                // longest span interpolated across [s]
};

struct StampedPose {
  double t = 0;  // mocap clock [s]
  Pose T_world_body = Pose::Identity();
};

class PoseHistory {
 public:
  explicit PoseHistory(PoseHistoryOptions options = {});

  // Appends a frame; times must increase and the pose must be a valid rigid transform.
  Status push(double t_mocap, const Pose& T_world_body);

  // The body pose at a sensor timestamp.
  Result<Pose> at_sensor_time(double t_sensor) const;
  // The body pose at a mocap timestamp.
  Result<Pose> at_mocap_time(double t_mocap) const;

  void set_offset(double sensor_to_mocap_offset_s) {
    options_.sensor_to_mocap_offset_s = sensor_to_mocap_offset_s;
  }
  double offset() const { return options_.sensor_to_mocap_offset_s; }
  std::size_t size() const { return poses_.size(); }
  bool empty() const { return poses_.empty(); }
  const StampedPose& oldest() const { return poses_.front(); }
  const StampedPose& newest() const { return poses_.back(); }
  void clear() { poses_.clear(); }

 private:
  PoseHistoryOptions options_;
  std::deque<StampedPose> poses_;
};

// Interpolates between two poses: position linearly, rotation by slerp, at fraction s in [0, 1].
Pose interpolate(const Pose& a, const Pose& b, double s);

}  // namespace stepmap::localize
