#include "stepmap/apps/localize_overhead_stages.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "stepmap/core/calibration_file.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/kinematics.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/overhead.h"

namespace stepmap::apps {

namespace {

nlohmann::json pose_json(const Pose& p) {
  const Eigen::Vector3d t = p.translation();
  return {{"x", t.x()}, {"y", t.y()}, {"z", t.z()}, {"theta", yaw_of(p)}};
}

}  // namespace

Result<localize::OverheadCamera> overhead_camera(const LocalizeOverheadOptions& o) {
  auto calibration = read_calibration(o.calib);
  if (!calibration) return calibration.error();
  localize::OverheadCamera camera{calibration->camera, Pose::Identity()};
  std::optional<Pose> T_world_cam = calibration->T_world_cam;
  if (!o.floor.empty()) {
    auto floor = read_calibration(o.floor);
    if (!floor) return floor.error();
    T_world_cam = floor->T_world_cam;
    if (!T_world_cam)
      return make_error(o.floor + ": no floor pose (T_world_cam); run `stepmap calibrate floor`");
  }
  if (!T_world_cam)
    return make_error(o.calib +
                      ": the calibration has no floor pose (T_world_cam); give --floor from "
                      "`stepmap calibrate floor`");
  camera.T_world_cam = *T_world_cam;
  return camera;
}

Result<OverheadPosture> overhead_posture(const LocalizeOverheadOptions& o,
                                         const RobotModel& robot) {
  if (!o.support.empty() && o.support != "left" && o.support != "right")
    return make_error("--support must be left or right, not '" + o.support + "'");
  OverheadPosture p;
  p.left_support = o.support != "right";
  if (o.robot_log.empty()) {
    auto standing = localize::standing_posture(robot.chain, robot.stance_width);
    if (!standing) return standing.error();
    p.legs = *standing;
    return p;
  }
  auto log = read_robot_csv(o.robot_log);
  if (!log) return log.error();
  if (o.time < 0)
    return make_error("--robot-log needs --time (the image's time on robot.csv's clock)");
  auto sample = leg_angles_from_log(*log, o.time);
  if (!sample) return make_error(o.robot_log + ": " + sample.message());
  p.legs = sample->legs;
  if (o.support.empty()) p.left_support = sample->left_support;
  return p;
}

nlohmann::json stance_json(const localize::StanceEstimate& e, const LocalizeOverheadOptions& o,
                           bool left_support, bool corrected) {
  nlohmann::json out;
  out["head"] = pose_json(e.T_world_head);
  out["left_foot"] = pose_json(e.feet.left);
  out["right_foot"] = pose_json(e.feet.right);
  out["stance"] = left_support ? "left" : "right";
  out["head_height"] = e.head_height;
  out["posture"] = o.robot_log.empty() ? "standing" : "encoders";
  out["corrected"] = corrected;
  nlohmann::json marks = nlohmann::json::array();
  for (std::size_t k = 0; k < 3; ++k) {
    marks.push_back({{"pixel", {e.sighting.pixel[k].x(), e.sighting.pixel[k].y()}},
                     {"floor", {e.sighting.floor[k].x(), e.sighting.floor[k].y()}}});
  }
  out["markers"] = marks;  // the chain's head_markers order: front, rear left, rear right
  out["layout_rms_m"] = e.sighting.layout_rms_m;
  return out;
}

Status locate_overhead_objects(const LocalizeOverheadOptions& o, const ImageRGB8& image,
                               const localize::OverheadCamera& camera, nlohmann::json& out) {
  std::vector<ColourClass> classes = localize::overhead_colour_classes();
  if (!o.classes.empty()) {
    auto read = read_colour_classes(o.classes);
    if (!read) return read.error();
    classes = *read;
  }
  for (const ColourClass& c : classes) {
    if (c.name != "target" && c.name != "obstacle") continue;
    auto object = localize::locate_colour_object(image, camera, c,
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
  return ok_status();
}

Result<OccupancyGrid> localized_obstacle_map(const LocalizeOverheadOptions& o,
                                             const RobotModel& robot,
                                             const localize::StanceEstimate& e,
                                             const OverheadPosture& p, nlohmann::json& out) {
  if (o.depth_calib.empty())
    return make_error("--depth needs --depth-calib (the depth camera's calibration with its pose)");
  auto depth_calibration = read_calibration(o.depth_calib);
  if (!depth_calibration) return depth_calibration.error();
  if (!(depth_calibration->depth_scale > 0))
    return make_error(o.depth_calib + ": no depth_scale (counts per metre)");
  auto grid = parse_grid(o.grid);
  if (!grid) return make_error("--grid: " + grid.message());
  auto depth = read_depth_png16(o.depth, depth_calibration->depth_scale);
  if (!depth) return depth.error();
  const std::vector<BodyBox> body = robot_body_boxes(
      robot, e.T_world_head * pelvis_to_head(robot.chain).inverse(), p.legs[0], p.legs[1]);
  auto map = overhead_obstacle_map(*depth, *depth_calibration, *grid, body, o.obstacle_height);
  if (!map) return make_error(o.depth + ": " + map.message());
  std::size_t occupied = 0, seen = 0;
  for (const std::int8_t c : map->cells) {
    occupied += c == kOccOccupied;
    seen += c != kOccUnknown;
  }
  out["obstacle_map"] = {
      {"occupied_cells", occupied}, {"seen_cells", seen}, {"resolution", grid->resolution}};
  return map;
}

}  // namespace stepmap::apps
