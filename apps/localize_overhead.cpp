// `stepmap localize overhead`: the head pose, both feet and the stance from one overhead image.
#include "stepmap/apps/overhead.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/localize_overhead_stages.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/overhead.h"

namespace stepmap::apps {

int run_localize_overhead(const LocalizeOverheadOptions& o) {
  auto camera = overhead_camera(o);
  auto robot = camera ? load_robot(o.robot) : Result<RobotModel>(camera.error());
  auto p = robot ? overhead_posture(o, *robot) : Result<OverheadPosture>(robot.error());
  if (!p) {
    spdlog::error("{}", p.message());
    return kExitUsage;
  }
  std::optional<localize::FootCorrection> correction;
  if (!o.correction.empty()) {
    auto c = localize::read_foot_correction(o.correction);
    if (!c) {
      spdlog::error("{}", c.message());
      return kExitUsage;
    }
    correction = *c;
  }
  auto image = read_image_rgb8(o.image);
  if (!image) {
    spdlog::error("{}", image.message());
    return kExitUsage;
  }
  localize::StanceOptions options;
  options.parallax = !o.no_parallax;
  options.correction = correction ? &*correction : nullptr;
  auto e =
      localize::localize_stance(*image, *camera, robot->chain, p->legs, p->left_support, options);
  if (!e) {
    spdlog::error("{}: {}", o.image, e.message());
    return kExitNotMet;
  }
  nlohmann::json out = stance_json(*e, o, p->left_support, correction.has_value());
  // The colour classes, the depth image and its calibration are input: refused with 2.
  if (Status located = locate_overhead_objects(o, *image, *camera, out); !located) {
    spdlog::error("{}", located.message());
    return kExitUsage;
  }
  if (!o.depth.empty()) {
    auto map = localized_obstacle_map(o, *robot, *e, *p, out);
    if (!map) {
      spdlog::error("{}", map.message());
      return kExitUsage;
    }
    if (!o.map_out.empty()) {
      if (Status written = write_occupancy_map(o.map_out, *map); !written) {
        spdlog::error("{}", written.message());
        return kExitEnvironment;
      }
      out["obstacle_map"]["file"] = o.map_out;
    }
  }
  std::printf("%s\n", out.dump(2).c_str());
  return kExitOk;
}

}  // namespace stepmap::apps
