// `stepmap localize overhead`: the head pose, both feet and the stance from one overhead image.
#include "apps/overhead.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/calibration_file.h"
#include "core/colour_classes.h"
#include "core/depth_image.h"
#include "core/grid_spec.h"
#include "core/image_io.h"
#include "core/kinematics.h"
#include "core/occupancy_grid.h"
#include "core/pose.h"
#include "core/recording.h"
#include "core/robot_body.h"
#include "core/robot_model.h"
#include "localize/overhead.h"

namespace stepmap::apps {

namespace {

nlohmann::json pose_json(const Pose& p) {
  const Eigen::Vector3d t = p.translation();
  return {{"x", t.x()}, {"y", t.y()}, {"z", t.z()}, {"theta", yaw_of(p)}};
}

}  // namespace

int run_localize_overhead(const LocalizeOverheadOptions& o) {
  auto calibration = read_calibration(o.calib);
  if (!calibration) {
    spdlog::error("{}", calibration.message());
    return 1;
  }
  localize::OverheadCamera camera{calibration->camera, Pose::Identity()};
  std::optional<Pose> T_world_cam = calibration->T_world_cam;
  if (!o.floor.empty()) {
    auto floor = read_calibration(o.floor);
    if (!floor) {
      spdlog::error("{}", floor.message());
      return 1;
    }
    T_world_cam = floor->T_world_cam;
    if (!T_world_cam) {
      spdlog::error("{}: no floor pose (T_world_cam); run `stepmap calibrate floor`", o.floor);
      return 1;
    }
  }
  if (!T_world_cam) {
    spdlog::error(
        "{}: the calibration has no floor pose (T_world_cam); give --floor from "
        "`stepmap calibrate floor`",
        o.calib);
    return 1;
  }
  camera.T_world_cam = *T_world_cam;
  auto robot = load_robot(o.robot);
  if (!robot) {
    spdlog::error("{}", robot.message());
    return 1;
  }
  if (!o.support.empty() && o.support != "left" && o.support != "right") {
    spdlog::error("--support must be left or right, not '{}'", o.support);
    return 1;
  }
  std::array<LegAngles, 2> legs{};
  bool left_support = o.support != "right";
  if (!o.robot_log.empty()) {
    auto log = read_robot_csv(o.robot_log);
    if (!log) {
      spdlog::error("{}", log.message());
      return 1;
    }
    if (o.time < 0) {
      spdlog::error("--robot-log needs --time (the image's time on robot.csv's clock)");
      return 1;
    }
    auto sample = leg_angles_from_log(*log, o.time);
    if (!sample) {
      spdlog::error("{}: {}", o.robot_log, sample.message());
      return 1;
    }
    legs = sample->legs;
    if (o.support.empty()) left_support = sample->left_support;
  } else {
    auto standing = localize::standing_posture(robot->chain, robot->stance_width);
    if (!standing) {
      spdlog::error("{}", standing.message());
      return 1;
    }
    legs = *standing;
  }
  std::optional<localize::FootCorrection> correction;
  if (!o.correction.empty()) {
    auto c = localize::read_foot_correction(o.correction);
    if (!c) {
      spdlog::error("{}", c.message());
      return 1;
    }
    correction = *c;
  }
  auto image = read_image_rgb8(o.image);
  if (!image) {
    spdlog::error("{}", image.message());
    return 1;
  }
  localize::StanceOptions options;
  options.parallax = !o.no_parallax;
  options.correction = correction ? &*correction : nullptr;
  auto e = localize::localize_stance(*image, camera, robot->chain, legs, left_support, options);
  if (!e) {
    spdlog::error("{}: {}", o.image, e.message());
    return 1;
  }
  nlohmann::json out;
  out["head"] = pose_json(e->T_world_head);
  out["left_foot"] = pose_json(e->feet.left);
  out["right_foot"] = pose_json(e->feet.right);
  out["stance"] = left_support ? "left" : "right";
  out["head_height"] = e->head_height;
  out["posture"] = o.robot_log.empty() ? "standing" : "encoders";
  out["corrected"] = correction.has_value();
  nlohmann::json marks = nlohmann::json::array();
  for (std::size_t k = 0; k < 3; ++k) {
    marks.push_back({{"pixel", {e->sighting.pixel[k].x(), e->sighting.pixel[k].y()}},
                     {"floor", {e->sighting.floor[k].x(), e->sighting.floor[k].y()}}});
  }
  out["markers"] = marks;  // the chain's head_markers order: front, rear left, rear right
  out["layout_rms_m"] = e->sighting.layout_rms_m;

  // The world from above.
  std::vector<ColourClass> classes = localize::overhead_colour_classes();
  if (!o.classes.empty()) {
    auto read = read_colour_classes(o.classes);
    if (!read) {
      spdlog::error("{}", read.message());
      return 1;
    }
    classes = *read;
  }
  for (const ColourClass& c : classes) {
    if (c.name != "target" && c.name != "obstacle") continue;
    auto object = localize::locate_colour_object(*image, camera, c,
                                                 c.name == "target" ? o.target_height : 0.0);
    if (!object) {
      out[c.name] = nullptr;
      spdlog::warn("{}", object.message());
      continue;
    }
    out[c.name] = {{"x", object->floor.x()},
                   {"y", object->floor.y()},
                   {"pixels", object->pixels},
                   {"pixel", {object->pixel.x(), object->pixel.y()}}};
  }
  if (!o.depth.empty()) {
    if (o.depth_calib.empty()) {
      spdlog::error("--depth needs --depth-calib (the depth camera's calibration with its pose)");
      return 1;
    }
    auto depth_calibration = read_calibration(o.depth_calib);
    if (!depth_calibration) {
      spdlog::error("{}", depth_calibration.message());
      return 1;
    }
    if (!(depth_calibration->depth_scale > 0)) {
      spdlog::error("{}: no depth_scale (counts per metre)", o.depth_calib);
      return 1;
    }
    auto grid = parse_grid(o.grid);
    if (!grid) {
      spdlog::error("--grid: {}", grid.message());
      return 1;
    }
    auto depth = read_depth_png16(o.depth, depth_calibration->depth_scale);
    if (!depth) {
      spdlog::error("{}", depth.message());
      return 1;
    }
    // The robot's own body, where the localization puts it, is not an obstacle.
    const std::vector<BodyBox> body = robot_body_boxes(
        *robot, e->T_world_head * pelvis_to_head(robot->chain).inverse(), legs[0], legs[1]);
    auto map = overhead_obstacle_map(*depth, *depth_calibration, *grid, body, o.obstacle_height);
    if (!map) {
      spdlog::error("{}: {}", o.depth, map.message());
      return 1;
    }
    std::size_t occupied = 0, seen = 0;
    for (const std::int8_t c : map->cells) {
      occupied += c == kOccOccupied;
      seen += c != kOccUnknown;
    }
    out["obstacle_map"] = {
        {"occupied_cells", occupied}, {"seen_cells", seen}, {"resolution", grid->resolution}};
    if (!o.map_out.empty()) {
      if (auto w = write_occupancy_map(o.map_out, *map); !w) {
        spdlog::error("{}", w.message());
        return 1;
      }
      out["obstacle_map"]["file"] = o.map_out;
    }
  }
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

}  // namespace stepmap::apps
