// `stepmap calibrate extrinsics`: T_body_sensor by hand-eye calibration over a recording.
#include "stepmap/apps/calibrate.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <numbers>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/calib/camera_calibration.h"
#include "stepmap/calib/chessboard.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/recording.h"
#include "stepmap/localize/pose_history.h"
#include "stepmap/localize/rigid_body.h"

namespace stepmap::apps {

int run_calibrate_extrinsics(const CalibrateExtrinsicsOptions& o) {
  auto board = calib::parse_board(o.board, o.square);
  if (!board) {
    spdlog::error("{}", board.message());
    return kExitUsage;
  }
  auto recording = open_recording(o.recording);
  if (!recording) {
    spdlog::error("{}", recording.message());
    return kExitUsage;
  }
  const SensorEntry* sensor = recording->sensor(o.sensor);
  if (!sensor || sensor->kind != "camera" || sensor->body.empty()) {
    spdlog::error("calibrate extrinsics: '{}' is not a camera on a mocap body in {}/sensors.yaml",
                  o.sensor, o.recording);
    return kExitUsage;
  }
  auto calibration = read_calibration((recording->root / sensor->calibration).string());
  if (!calibration) {
    spdlog::error("{}", calibration.message());
    return kExitUsage;
  }
  // The body's track from every mocap frame; frames where the body cannot be fitted are gaps.
  const MocapBody& body = *recording->body(sensor->body);
  const MocapTrial& trial = recording->mocap.trial;
  localize::PoseHistoryOptions history_options;
  history_options.capacity = trial.frame_count() + 1;
  history_options.sensor_to_mocap_offset_s = o.offset;
  history_options.max_gap_s = 3.5 / trial.rate_hz;
  localize::PoseHistory history(history_options);
  const auto columns = localize::marker_columns(body, trial);
  std::size_t unfit = 0;
  for (std::size_t f = 0; f < trial.frame_count(); ++f) {
    auto fit = localize::fit_body_in_frame(body, trial, columns, f);
    if (!fit) {
      if (unfit++ < 3) spdlog::warn("{}", fit.message());
      continue;
    }
    (void)history.push(trial.times[f], fit->T_world_body);
  }
  if (unfit > 0) spdlog::warn("body '{}' could not be fitted in {} mocap frames", body.name, unfit);
  std::vector<calib::HandEyeView> views;
  for (const FrameEntry& frame : recording->frames.at(sensor->name)) {
    const std::string file = recording->frame_file(sensor->name, frame).string();
    const cv::Mat grey = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) {
      spdlog::warn("frame {}: {} cannot be read; skipped", frame.index, file);
      continue;
    }
    auto corners = calib::detect_corners(grey, *board);
    if (!corners) {
      spdlog::warn("frame {}: {}; skipped", frame.index, corners.message());
      continue;
    }
    auto pose = history.at_sensor_time(frame.t);
    if (!pose) {
      spdlog::warn("frame {}: {}; skipped", frame.index, pose.message());
      continue;
    }
    auto markers = localize::markers_at_time(trial, columns, frame.t + o.offset);
    views.push_back({*pose, std::move(*corners),
                     markers ? std::move(*markers) : std::vector<Eigen::Vector3d>{}});
  }
  calib::HandEyeOptions hand_eye;
  hand_eye.markers_in_body = body.markers_in_body;
  auto result = calib::calibrate_hand_eye(calibration->camera, *board, views, hand_eye);
  if (!result) {
    spdlog::error("{}", result.message());
    return kExitNotMet;
  }
  const Eigen::Vector3d t = result->T_body_cam.translation();
  const Eigen::AngleAxisd r(result->T_body_cam.linear());
  std::printf(
      "%zu views; T_body_%s: translation (%.4f, %.4f, %.4f) m, rotation %.3f deg; "
      "reprojection %.3f px (%.3f before refinement), markers %.3f mm%s\n",
      result->views, sensor->name.c_str(), t.x(), t.y(), t.z(),
      r.angle() * 180.0 / std::numbers::pi, result->rms_px, result->initial_rms_px,
      result->marker_rms_m * 1000, result->joint_fit ? "" : " (body poses held exact)");
  std::vector<MocapBody> bodies = recording->bodies;
  for (MocapBody& b : bodies) {
    if (b.name == body.name) {
      b.sensor = sensor->name;
      b.T_body_sensor = result->T_body_cam;
    }
  }
  const std::string out = o.out.empty() ? (recording->root / "bodies.yaml").string() : o.out;
  if (auto ok = write_bodies(out, bodies); !ok) {
    spdlog::error("{}", ok.message());
    return kExitEnvironment;
  }
  std::printf("wrote %s\n", out.c_str());
  return kExitOk;
}

}  // namespace stepmap::apps
