#pragma once
// The last N mocap poses of one body, queried at sensor timestamps: the sensor's clock plus a
// fixed offset gives mocap time (t_mocap = t_sensor + sensor_to_mocap_offset_s, which folds in
// the mocap system's latency); the pose there is interpolated between the two bracketing frames
// (linear in position, slerp in rotation). A time outside the history, or inside a gap longer than
// the allowed one (the body was occluded), is an error, never an extrapolation.
#include <array>
#include <cstddef>
#include <deque>
#include <span>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/pose.h"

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

// The half windows choose_smoothing_windows tries by default [s]: from a few mocap frames to
// half a step cycle.
inline constexpr std::array<double, 6> kSmoothingWindowCandidates{0.02, 0.04, 0.08,
                                                                  0.15, 0.25, 0.4};

// Smoothing windows chosen by leave-one-out cross-validation, and each candidate's score.
struct SmoothingWindows {
  double position_s = 0, rotation_s = 0;                 // half windows
  std::vector<double> position_cv_rms, rotation_cv_rms;  // [m], [rad], per candidate
  std::size_t frames_scored = 0;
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
  // The same, smoothed: a local quadratic fit (tricube weights) to the frames within
  // +- half_window_s, in position and in rotation (as rotation vectors about the interpolated
  // pose). It is centred, so a smooth motion comes out without lag; it takes out the marker noise
  // that plain interpolation keeps. Its noise then no longer depends on where t falls between two
  // mocap frames. Needs two frames on each side of t inside the window, and no gap over the limit.
  // The rotation may take a wider window than the position (marker noise moves a body's
  // rotation far more than its centre); 0: the same.
  Result<Pose> smoothed_at_mocap_time(double t_mocap, double half_window_s,
                                      double rotation_half_window_s = 0) const;

  // The half windows for smoothed_at_mocap_time that predict held-out frames best (leave-one-out
  // cross-validation over every `stride`-th frame, position and rotation each on its own): a
  // body that moves slowly under noisy markers gets a wide window, one that turns quickly a
  // narrow one. The data decide the trade between noise and lag.
  Result<SmoothingWindows> choose_smoothing_windows(
      std::span<const double> candidates_s = kSmoothingWindowCandidates,
      std::size_t stride = 4) const;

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
