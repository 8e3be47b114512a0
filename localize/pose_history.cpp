#include "localize/pose_history.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace stepmap::localize {

PoseHistory::PoseHistory(PoseHistoryOptions options) : options_(options) {
  options_.capacity = std::max<std::size_t>(options_.capacity, 2);
}

Status PoseHistory::push(double t_mocap, const Pose& T_world_body) {
  if (!std::isfinite(t_mocap)) return make_error("pose history: non-finite mocap time");
  if (!poses_.empty() && !(t_mocap > poses_.back().t)) {
    return make_error("pose history: mocap time " + std::to_string(t_mocap) +
                      " s does not follow the newest frame at " + std::to_string(poses_.back().t) +
                      " s");
  }
  STEPMAP_TRY(validate_pose(T_world_body, "pose history: T_world_body"));
  if (poses_.size() == options_.capacity) poses_.pop_front();
  poses_.push_back({t_mocap, T_world_body});
  return ok_status();
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  Pose out = Pose::Identity();
  out.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  out.translation() = (1.0 - s) * a.translation() + s * b.translation();
  return out;
}

Result<Pose> PoseHistory::at_sensor_time(double t_sensor) const {
  if (!std::isfinite(t_sensor)) return make_error("pose history: non-finite sensor timestamp");
  return at_mocap_time(t_sensor + options_.sensor_to_mocap_offset_s);
}

Result<Pose> PoseHistory::at_mocap_time(double t) const {
  if (poses_.empty()) return make_error("pose history: empty");
  if (t < poses_.front().t || t > poses_.back().t) {
    return make_error("pose history: time " + std::to_string(t) + " s is outside the history [" +
                      std::to_string(poses_.front().t) + ", " + std::to_string(poses_.back().t) +
                      "] s (no extrapolation)");
  }
  const auto after = std::lower_bound(poses_.begin(), poses_.end(), t,
                                      [](const StampedPose& p, double v) { return p.t < v; });
  if (after->t == t) return after->T_world_body;
  const auto before = after - 1;
  const double span = after->t - before->t;
  if (span > options_.max_gap_s) {
    return make_error("pose history: time " + std::to_string(t) + " s falls in a " +
                      std::to_string(span * 1000) + " ms gap of the body's track (limit " +
                      std::to_string(options_.max_gap_s * 1000) + " ms)");
  }
  return interpolate(before->T_world_body, after->T_world_body, (t - before->t) / span);
}

}  // namespace stepmap::localize
