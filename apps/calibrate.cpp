#include "apps/calibrate.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "apps/sensor_frames.h"
#include "calib/camera_calibration.h"
#include "calib/tof_offsets.h"
#include "core/calibration_file.h"
#include "core/colour_classes.h"
#include "core/depth_image.h"
#include "core/image_io.h"
#include "core/mocap.h"
#include "core/mocap_body.h"
#include "core/recording.h"
#include "core/robot_body.h"
#include "localize/mounting.h"
#include "localize/pose_history.h"
#include "localize/rigid_body.h"

namespace stepmap::apps {

namespace {

Result<std::vector<double>> parse_numbers(const std::string& text, std::size_t count,
                                          const char* what) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return make_error(std::string(what) + ": '" + item + "' is not a number");
    }
  }
  if (v.size() != count) {
    return make_error(std::string(what) + ": expected " + std::to_string(count) +
                      " comma-separated numbers, got " + std::to_string(v.size()));
  }
  return v;
}

void print_camera(const CameraCalibration& c) {
  const CameraModel& m = c.camera;
  std::printf("image %ux%u  fx %.4f  fy %.4f  cx %.4f  cy %.4f\n", m.width, m.height, m.fx, m.fy,
              m.cx, m.cy);
  const auto d = m.distortion.as_opencv();
  std::printf("distortion k1 %.6f k2 %.6f p1 %.6f p2 %.6f k3 %.6f", d[0], d[1], d[2], d[3], d[4]);
  if (c.distortion_terms == 8) std::printf(" k4 %.6f k5 %.6f k6 %.6f", d[5], d[6], d[7]);
  std::printf("\nRMS reprojection error %.4f px\n", c.rms_px);
}

}  // namespace

int run_calibrate_camera(const CalibrateCameraOptions& o) {
  auto board = calib::parse_board(o.board, o.square);
  if (!board) {
    spdlog::error("{}", board.message());
    return 2;
  }
  calib::IntrinsicsOptions options;
  options.fix_aspect = o.fix_aspect;
  options.rational = o.rational;
  options.zero_tangent = o.zero_tangent;
  auto run = calib::calibrate_intrinsics_from_folder(o.images, *board, options);
  if (!run) {
    spdlog::error("{}", run.message());
    return 1;
  }
  for (const auto& s : run->skipped_views) spdlog::warn("skipped {}", s);
  std::printf("%zu views used\n", run->used_views.size());
  for (std::size_t i = 0; i < run->used_views.size(); ++i) {
    std::printf("  %-24s %.4f px\n", run->used_views[i].c_str(),
                run->calibration.per_view_rms_px[i]);
  }
  print_camera(run->calibration);
  if (auto ok = write_calibration(o.out, run->calibration); !ok) {
    spdlog::error("{}", ok.message());
    return 1;
  }
  std::printf("wrote %s\n", o.out.c_str());
  if (!o.ros_yaml.empty()) {
    const std::string name = std::filesystem::path(o.out).stem().string();
    if (auto ok = write_ros_camera_info(o.ros_yaml, run->calibration, name); !ok) {
      spdlog::error("{}", ok.message());
      return 1;
    }
    std::printf("wrote %s\n", o.ros_yaml.c_str());
  }
  return 0;
}

int run_calibrate_floor(const CalibrateFloorOptions& o) {
  auto board = calib::parse_board(o.board, o.square);
  auto calibration = read_calibration(o.calib);
  auto placement = parse_numbers(o.board_pose, 3, "--board-pose x,y,yaw_deg");
  for (const Status& s : {board.ok() ? ok_status() : Status(board.error()),
                          calibration.ok() ? ok_status() : Status(calibration.error()),
                          placement.ok() ? ok_status() : Status(placement.error())}) {
    if (!s) {
      spdlog::error("{}", s.message());
      return 2;
    }
  }
  // The board lies face up: its first inner corner at (x, y), its rows of corners heading yaw,
  // its z axis (x cross y) into the floor.
  const double yaw = (*placement)[2] * std::numbers::pi / 180.0;
  Pose T_world_board = Pose::Identity();
  T_world_board.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
                               .toRotationMatrix();
  T_world_board.translation() = Eigen::Vector3d((*placement)[0], (*placement)[1], 0);
  std::vector<calib::FloorBoardView> views;
  for (const std::string& image : o.images) {
    const cv::Mat grey = cv::imread(image, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) {
      spdlog::warn("skipped {}: cannot be read as an image", image);
      continue;
    }
    if (static_cast<std::uint32_t>(grey.cols) != calibration->camera.width ||
        static_cast<std::uint32_t>(grey.rows) != calibration->camera.height) {
      spdlog::warn("skipped {}: {}x{}, the calibration is for {}x{}", image, grey.cols, grey.rows,
                   calibration->camera.width, calibration->camera.height);
      continue;
    }
    auto corners = calib::detect_corners(grey, *board);
    if (!corners) {
      spdlog::warn("skipped {}: {}", image, corners.message());
      continue;
    }
    views.push_back({std::move(*corners), T_world_board});
  }
  if (views.empty()) {
    spdlog::error("calibrate floor: the board was found in none of the images");
    return 1;
  }
  auto pose = calib::floor_pose(calibration->camera, *board, views);
  if (!pose) {
    spdlog::error("{}", pose.message());
    return 1;
  }
  CameraCalibration out = *calibration;
  out.T_world_cam = pose->T_world_cam;
  out.floor_rms_px = pose->rms_px;
  const Eigen::Vector3d c = pose->T_world_cam.translation();
  std::printf("%zu views; camera centre (%.4f, %.4f, %.4f) m; reprojection %.4f px\n", views.size(),
              c.x(), c.y(), c.z(), pose->rms_px);
  if (auto ok = write_calibration(o.out, out); !ok) {
    spdlog::error("{}", ok.message());
    return 1;
  }
  std::printf("wrote %s\n", o.out.c_str());
  return 0;
}

int run_calibrate_extrinsics(const CalibrateExtrinsicsOptions& o) {
  auto board = calib::parse_board(o.board, o.square);
  if (!board) {
    spdlog::error("{}", board.message());
    return 2;
  }
  auto recording = open_recording(o.recording);
  if (!recording) {
    spdlog::error("{}", recording.message());
    return 2;
  }
  const SensorEntry* sensor = recording->sensor(o.sensor);
  if (!sensor || sensor->kind != "camera" || sensor->body.empty()) {
    spdlog::error("calibrate extrinsics: '{}' is not a camera on a mocap body in {}/sensors.yaml",
                  o.sensor, o.recording);
    return 2;
  }
  auto calibration = read_calibration((recording->root / sensor->calibration).string());
  if (!calibration) {
    spdlog::error("{}", calibration.message());
    return 2;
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
    return 1;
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
    return 1;
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int run_calibrate_mounting(const CalibrateMountingOptions& o) {
  double length = 0, width = 0;
  {
    char comma = 0;
    std::istringstream in(o.size);
    if (!(in >> length >> comma >> width) || comma != ',' || !(length > 0) || !(width > 0)) {
      spdlog::error("calibrate mounting: --size '{}' is not LENGTH,WIDTH in metres", o.size);
      return 2;
    }
  }
  auto classes = read_colour_classes(o.classes);
  if (!classes) {
    spdlog::error("calibrate mounting: {}", classes.message());
    return 2;
  }
  const auto cls = std::find_if(classes->begin(), classes->end(),
                                [&](const ColourClass& c) { return c.name == o.colour_class; });
  if (cls == classes->end()) {
    spdlog::error("calibrate mounting: no class '{}' in {}", o.colour_class, o.classes);
    return 2;
  }
  auto recording = open_recording(o.recording);
  if (!recording) {
    spdlog::error("calibrate mounting: {}", recording.message());
    return 2;
  }
  const MocapBody* obstacle = recording->body(o.obstacle);
  if (!obstacle) {
    spdlog::error("calibrate mounting: no body '{}' in {}", o.obstacle,
                  (recording->root / "bodies.yaml").string());
    return 2;
  }
  SensorFramesOptions frames_options;
  frames_options.sensor = o.sensor;
  frames_options.kinds = {"camera"};
  frames_options.offset_s = o.offset;
  if (!recording->robot.states.empty()) {
    auto model = load_robot(o.robot);
    if (!model) {
      spdlog::error("calibrate mounting: {}", model.message());
      return 2;
    }
    frames_options.robot = std::move(*model);
  }
  auto sensor = sensor_frames(*recording, frames_options);
  if (!sensor) {
    spdlog::error("calibrate mounting: {}", sensor.message());
    return 2;
  }
  if (!sensor->body_track) {
    spdlog::error("calibrate mounting: '{}' is not on a mocap body", sensor->sensor.name);
    return 2;
  }
  const localize::PoseHistory obstacle_track = body_track(*recording, *obstacle, o.offset);
  // Both tracks smoothed, each with the windows cross-validation picks for it: the head's
  // interpolated rotation noise (about 2 mrad with the simulator's markers) is 4 mm on the floor
  // 2 m ahead, more than the mounting error sought.
  auto head_windows = sensor->body_track->choose_smoothing_windows();
  auto obstacle_windows = obstacle_track.choose_smoothing_windows();
  if (!head_windows || !obstacle_windows) {
    spdlog::error("calibrate mounting: {}",
                  !head_windows ? head_windows.message() : obstacle_windows.message());
    return 1;
  }
  std::printf(
      "track smoothing (cross-validated): head +- %.0f / %.0f ms, obstacle +- %.0f / %.0f "
      "ms (position / rotation)\n",
      1e3 * head_windows->position_s, 1e3 * head_windows->rotation_s,
      1e3 * obstacle_windows->position_s, 1e3 * obstacle_windows->rotation_s);
  const Pose T_body_sensor = sensor->T_body_sensor;
  const CameraModel& camera = sensor->calibration.camera;
  std::vector<localize::MountingFrame> frames;
  std::size_t hidden = 0;
  for (const SensorFrame& f : sensor->frames) {
    auto T_world_body = sensor->body_track->smoothed_at_mocap_time(
        f.stamp + o.offset, head_windows->position_s, head_windows->rotation_s);
    auto T_world_obstacle = obstacle_track.smoothed_at_mocap_time(
        f.stamp + o.offset, obstacle_windows->position_s, obstacle_windows->rotation_s);
    if (!T_world_body || !T_world_obstacle) continue;
    auto image = read_image_rgb8(f.file);
    if (!image) {
      spdlog::warn("frame {}: {}; skipped", f.index, image.message());
      continue;
    }
    if (image->width != camera.width || image->height != camera.height) {
      spdlog::warn("frame {}: image is {}x{}, the camera {}x{}; skipped", f.index, image->width,
                   image->height, camera.width, camera.height);
      continue;
    }
    localize::MountingFrame frame;
    frame.T_world_body = *T_world_body;
    frame.T_world_obstacle = *T_world_obstacle;
    frame.stamp = f.stamp;
    // Outline points whose floor the robot's legs hide (under the current mounting) are the
    // legs' outline, not the obstacle's.
    const Pose T_world_cam = *T_world_body * T_body_sensor;
    const Eigen::Vector3d eye = T_world_cam.translation();
    for (const Eigen::Vector2d& p : localize::class_outline(*image, *cls, *classes)) {
      double x = 0, y = 0;
      undistort_normalized(camera.distortion, (p.x() - camera.cx) / camera.fx,
                           (p.y() - camera.cy) / camera.fy, x, y);
      const Eigen::Vector3d d = T_world_cam.linear() * Eigen::Vector3d(x, y, 1);
      if (!(d.z() < 0)) continue;
      const Eigen::Vector3d hit = eye - (eye.z() - o.height) / d.z() * d;
      if (f.body && line_of_sight_blocked(eye, hit.x(), hit.y(), *f.body, o.body_margin)) {
        ++hidden;
        continue;
      }
      frame.outline.push_back(p);
    }
    if (!frame.outline.empty()) frames.push_back(std::move(frame));
  }
  localize::MountingOptions options;
  options.length = length;
  options.width = width;
  options.height = o.height;
  auto fit = localize::refine_mounting(camera, frames, T_body_sensor, options);
  if (!fit) {
    spdlog::error("calibrate mounting: {}", fit.message());
    return 1;
  }
  const Pose change = T_body_sensor.inverse() * fit->T_body_sensor;
  const Eigen::AngleAxisd turn(change.linear());
  std::printf(
      "mounting of %s on %s: from %zu frames, %zu outline points (%zu hidden by the robot): "
      "edge rms %.2f mm -> %.2f mm; moved %.2f mm and %.3f deg; sigma %.2f %.2f %.2f mm, %.3f %.3f "
      "%.3f deg\n",
      sensor->sensor.name.c_str(), sensor->sensor.body.c_str(), fit->frames, fit->points, hidden,
      1e3 * fit->rms_before_m, 1e3 * fit->rms_after_m, 1e3 * change.translation().norm(),
      turn.angle() * 180 / std::numbers::pi, 1e3 * fit->sigma[0], 1e3 * fit->sigma[1],
      1e3 * fit->sigma[2], fit->sigma[3] * 180 / std::numbers::pi,
      fit->sigma[4] * 180 / std::numbers::pi, fit->sigma[5] * 180 / std::numbers::pi);
  std::vector<MocapBody> bodies = recording->bodies;
  for (MocapBody& b : bodies) {
    if (b.name == sensor->sensor.body) b.T_body_sensor = fit->T_body_sensor;
  }
  const std::string out = o.out.empty() ? (recording->root / "bodies.yaml").string() : o.out;
  if (auto ok = write_bodies(out, bodies); !ok) {
    spdlog::error("{}", ok.message());
    return 1;
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int run_calibrate_tof(const CalibrateTofOptions& o) {
  auto calibration = read_calibration(o.calib);
  if (!calibration) {
    spdlog::error("{}", calibration.message());
    return 2;
  }
  auto frames = read_frames_csv((std::filesystem::path(o.frames) / "frames.csv").string());
  if (!frames) {
    spdlog::error("{}", frames.message());
    return 2;
  }
  std::vector<DepthImage> ranges;
  for (const FrameEntry& f : *frames) {
    const std::string file = (std::filesystem::path(o.frames) / f.files.at(0)).string();
    auto range = read_depth_tiff(file);
    if (!range) {
      spdlog::warn("frame {}: {}; skipped", f.index, range.message());
      continue;
    }
    ranges.push_back(std::move(*range));
  }
  auto mask = calib::estimate_tof_offsets(ranges, calibration->camera, Eigen::Vector3d::UnitZ(),
                                          o.wall_distance);
  if (!mask) {
    spdlog::error("{}", mask.message());
    return 1;
  }
  const std::filesystem::path out(o.out);
  const std::string mask_name = out.stem().string() + "_offsets.tiff";
  DepthImage image(calibration->camera.width, calibration->camera.height);
  image.metres = *mask;
  if (auto ok = write_depth_tiff((out.parent_path() / mask_name).string(), image); !ok) {
    spdlog::error("{}", ok.message());
    return 1;
  }
  CameraCalibration c = *calibration;
  c.offset_mask = mask_name;
  c.offset_valid_near = std::max(0.0, o.wall_distance - o.interval);
  c.offset_valid_far = o.wall_distance + o.interval;
  if (auto ok = write_calibration(o.out, c); !ok) {
    spdlog::error("{}", ok.message());
    return 1;
  }
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (float v : *mask) {
    if (!std::isfinite(v)) continue;
    sum += v;
    sum2 += v * v;
    ++n;
  }
  std::printf(
      "%zu wall frames; offsets for %zu of %zu pixels, mean %.2f mm, RMS %.2f mm; valid %.2f..%.2f "
      "m\nwrote %s\n",
      ranges.size(), n, mask->size(), n ? 1000 * sum / n : 0.0,
      n ? 1000 * std::sqrt(sum2 / n) : 0.0, c.offset_valid_near, c.offset_valid_far, o.out.c_str());
  return 0;
}

int run_mocap_info(const std::string& path) {
  auto file = read_mocap(path);
  if (!file) {
    spdlog::error("{}", file.message());
    return 1;
  }
  const MocapTrial& t = file->trial;
  std::printf(
      "%s\n  rate %.6g Hz, %zu frames from frame %u (%.4f s to %.4f s), %zu markers, units %s\n",
      path.c_str(), t.rate_hz, t.frame_count(), t.first_frame, t.times.front(), t.times.back(),
      t.marker_count(), file->units.c_str());
  const auto gaps = marker_gaps(t);
  std::size_t missing = 0;
  for (std::size_t m = 0; m < t.marker_count(); ++m) {
    missing += gaps[m].missing_frames;
    std::printf("  %-16s", t.labels[m].c_str());
    if (gaps[m].missing_frames == 0) {
      std::printf(" complete\n");
    } else {
      std::printf(" %zu frames unseen in %zu gaps (longest %zu)\n", gaps[m].missing_frames,
                  gaps[m].gaps, gaps[m].longest_gap);
    }
  }
  std::printf("  %zu marker samples unseen of %zu\n", missing, t.frame_count() * t.marker_count());
  for (const auto& n : file->notes) std::printf("  note: %s\n", n.c_str());
  return 0;
}

int run_mocap_convert(const std::string& in, const std::string& out) {
  auto file = read_mocap(in);
  if (!file) {
    spdlog::error("{}", file.message());
    return 1;
  }
  for (const auto& n : file->notes) spdlog::warn("{}: {}", in, n);
  if (auto ok = write_mocap(out, file->trial); !ok) {
    spdlog::error("{}", ok.message());
    return 1;
  }
  std::printf("wrote %s: %zu frames, %zu markers\n", out.c_str(), file->trial.frame_count(),
              file->trial.marker_count());
  return 0;
}

}  // namespace stepmap::apps
