#include "stepmap/localize/pose_history.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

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

namespace {

// Weighted local quadratic fits at d = 0 of the rows' channels (x, y, z or a rotation vector):
// tricube weights over the frames within +- half_window of t.
// `skip` (if not end) is left out of the fit: the leave-one-out prediction of cross-validation.
template <typename Rows>
Result<Eigen::Vector3d> local_quadratic(const Rows& poses, double t, double half_window,
                                        double max_gap, const auto& channels,
                                        typename Rows::const_iterator skip) {
  const auto first = std::lower_bound(poses.begin(), poses.end(), t - half_window,
                                      [](const StampedPose& p, double v) { return p.t < v; });
  const auto last = std::upper_bound(poses.begin(), poses.end(), t + half_window,
                                     [](double v, const StampedPose& p) { return v < p.t; });
  std::size_t before = 0, after = 0;
  for (auto it = first; it != last; ++it) {
    before += it != skip && it->t < t;
    after += it != skip && it->t > t;
    if (it != first && it->t - (it - 1)->t > max_gap) {
      return make_error("pose history: a " + std::to_string((it->t - (it - 1)->t) * 1000) +
                        " ms gap in the smoothing window at " + std::to_string(t) + " s");
    }
  }
  if (before < 2 || after < 2) {
    return make_error("pose history: too few frames around " + std::to_string(t) +
                      " s to smooth over +- " + std::to_string(half_window * 1000) + " ms");
  }
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d rhs = Eigen::Matrix3d::Zero();
  for (auto it = first; it != last; ++it) {
    if (it == skip) continue;
    const double d = (it->t - t) / half_window;  // in [-1, 1]
    const double a = 1 - std::abs(d * d * d);
    const double w = a * a * a;
    const Eigen::Vector3d basis(1, d, d * d);
    normal += w * basis * basis.transpose();
    rhs += w * basis * channels(*it).transpose();
  }
  const Eigen::Matrix3d coefficients = normal.ldlt().solve(rhs);
  return Eigen::Vector3d(coefficients.row(0).transpose());
}

// The channels the fits smooth: a frame's position, and its rotation as a rotation vector about
// R0 (the rotation the fit is centred on).
Eigen::Vector3d position_of(const StampedPose& p) {
  return p.T_world_body.translation();
}

Eigen::Vector3d rotation_about(const Eigen::Matrix3d& R0, const StampedPose& p) {
  const Eigen::AngleAxisd r(R0.transpose() * p.T_world_body.linear());
  return r.angle() * r.axis();
}

}  // namespace

Result<Pose> PoseHistory::smoothed_at_mocap_time(double t, double half_window_s,
                                                 double rotation_half_window_s) const {
  if (rotation_half_window_s == 0) rotation_half_window_s = half_window_s;
  if (!(half_window_s > 0) || !std::isfinite(half_window_s) || !(rotation_half_window_s > 0) ||
      !std::isfinite(rotation_half_window_s)) {
    return make_error("pose history: the smoothing windows must be positive");
  }
  auto centre = at_mocap_time(t);
  if (!centre) return centre.error();
  const Eigen::Matrix3d R0 = centre->linear();
  const auto rotation_channel = [&](const StampedPose& p) {
    return rotation_about(R0, p);
  };
  auto position =
      local_quadratic(poses_, t, half_window_s, options_.max_gap_s, position_of, poses_.end());
  if (!position) return position.error();
  auto rotation = local_quadratic(poses_, t, rotation_half_window_s, options_.max_gap_s,
                                  rotation_channel, poses_.end());
  if (!rotation) return rotation.error();
  Pose out = Pose::Identity();
  const double angle = rotation->norm();
  out.linear() = angle > 0 ? Eigen::Matrix3d(R0 * Eigen::AngleAxisd(angle, *rotation / angle)) : R0;
  out.translation() = *position;
  return out;
}

Result<SmoothingWindows> PoseHistory::choose_smoothing_windows(std::span<const double> candidates_s,
                                                               std::size_t stride) const {
  if (candidates_s.empty()) return make_error("pose history: no smoothing windows to choose from");
  for (double w : candidates_s) {
    if (!(w > 0) || !std::isfinite(w)) return make_error("pose history: a window must be positive");
  }
  stride = std::max<std::size_t>(stride, 1);
  const double reach = *std::max_element(candidates_s.begin(), candidates_s.end());
  const std::size_t n = candidates_s.size();
  std::vector<double> position(n, 0.0), rotation(n, 0.0);
  std::size_t scored = 0;
  // Leave-one-out: each held-out frame predicted from its neighbours within the window. A frame
  // is scored only if every window fits inside the track there without a gap, so that every
  // window is scored on the same frames.
  std::vector<Eigen::Vector3d> p(n), r(n);
  for (std::size_t i = 0; i < poses_.size(); i += stride) {
    const auto held = poses_.begin() + static_cast<std::ptrdiff_t>(i);
    if (held->t - reach < poses_.front().t || held->t + reach > poses_.back().t) continue;
    const Eigen::Matrix3d R0 = held->T_world_body.linear();
    const auto rotation_channel = [&](const StampedPose& q) {
      return rotation_about(R0, q);
    };
    bool all = true;
    for (std::size_t k = 0; k < n && all; ++k) {
      auto fit_p =
          local_quadratic(poses_, held->t, candidates_s[k], options_.max_gap_s, position_of, held);
      auto fit_r = local_quadratic(poses_, held->t, candidates_s[k], options_.max_gap_s,
                                   rotation_channel, held);
      all = fit_p.ok() && fit_r.ok();
      if (all) {
        p[k] = *fit_p - held->T_world_body.translation();
        r[k] = *fit_r;
      }
    }
    if (!all) continue;
    for (std::size_t k = 0; k < n; ++k) {
      position[k] += p[k].squaredNorm();
      rotation[k] += r[k].squaredNorm();
    }
    ++scored;
  }
  if (scored == 0) {
    return make_error(
        "pose history: the track is too short, or too broken, for the smoothing "
        "windows");
  }
  SmoothingWindows out;
  for (std::size_t k = 0; k < n; ++k) {
    out.position_cv_rms.push_back(std::sqrt(position[k] / scored));
    out.rotation_cv_rms.push_back(std::sqrt(rotation[k] / scored));
  }
  out.position_s = candidates_s[static_cast<std::size_t>(
      std::min_element(out.position_cv_rms.begin(), out.position_cv_rms.end()) -
      out.position_cv_rms.begin())];
  out.rotation_s = candidates_s[static_cast<std::size_t>(
      std::min_element(out.rotation_cv_rms.begin(), out.rotation_cv_rms.end()) -
      out.rotation_cv_rms.begin())];
  out.frames_scored = scored;
  return out;
}

}  // namespace stepmap::localize
