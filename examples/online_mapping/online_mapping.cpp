// Maps a stepmap recording frame by frame through the installed library, then plans a walk
// across the maps. The frames go to the MapBuilder as a driver would hand them over (an RGB8
// image, a depth image in metres, the sensor's pose from motion capture); no file lies between.
//   online_mapping RECORDING CLASSES OUT [START_X START_Y GOAL_X GOAL_Y]
// Writes OUT/height.yaml and OUT/occupancy.yaml with the settings `stepmap map depth` and
// `stepmap map camera` use by default, so the two can be compared cell for cell.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <stepmap/core/colour_classes.h>
#include <stepmap/core/depth_image.h>
#include <stepmap/core/image_io.h>
#include <stepmap/core/recording.h>
#include <stepmap/core/robot_model.h>
#include <stepmap/localize/sensor_frames.h>
#include <stepmap/loop/planner_view.h>
#include <stepmap/mapping/map_builder.h>
#include <stepmap/planner/planner.h>
#include <stepmap/version.h>

using namespace stepmap;

namespace {

int fail(const std::string& what) {
  std::fprintf(stderr, "online_mapping: %s\n", what.c_str());
  return 2;
}

// The sensor of `kind` in the recording, frame by frame: its calibration, and per frame its
// file, its pose and the robot's boxes.
Result<localize::SensorFrames> frames_of(const Recording& rec, const char* kind,
                                         const RobotModel& robot) {
  localize::SensorFramesOptions options;
  options.kinds = {kind};
  options.robot = robot;
  return localize::sensor_frames(rec, options);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 8)
    return fail("usage: online_mapping RECORDING CLASSES OUT [START_X START_Y GOAL_X GOAL_Y]");
  std::printf("stepmap %s\n", kVersion);
  auto rec = open_recording(argv[1]);
  auto classes = read_colour_classes(argv[2]);
  auto robot = load_robot("hrp2");
  if (!rec || !classes || !robot)
    return fail(!rec ? rec.message() : !classes ? classes.message() : robot.message());
  auto camera = frames_of(*rec, "camera", *robot);
  auto depth = frames_of(*rec, "depth", *robot);
  if (!camera || !depth) return fail(!camera ? camera.message() : depth.message());

  // [api-example] (docs/API.md shows the lines up to the closing mark, and a test checks it)
  // One builder for both sensors: each frame's kernels of both go to the device in one submit.
  mapping::MapSettings settings;
  settings.grid = *grid_from_extent(-2, -2, 4, 4, 0.01);
  settings.classes = *classes;
  settings.cameras = {{camera->calibration.camera, 0.03f}};
  mapping::RangeSensor range;
  range.camera = depth->calibration.camera;
  range.filters.steep_cos = static_cast<float>(std::cos(70 * std::numbers::pi / 180));
  range.filters.body_margin = 0.03f;
  settings.ranges = {range};
  auto builder = mapping::create_map_builder("vulkan", settings);
  if (!builder) return fail(builder.message());

  // Each recording frame is one frame of both sensors; a sensor whose frame is unusable (no
  // pose yet, an unreadable file) sits that frame out.
  std::size_t mapped = 0;
  for (std::size_t f = 0; f < camera->frames.size() && f < depth->frames.size(); ++f) {
    const localize::SensorFrame& cf = camera->frames[f];
    const localize::SensorFrame& df = depth->frames[f];
    auto image = read_image_rgb8(cf.file);
    auto metres = read_depth_png16(df.file, depth->calibration.depth_scale);
    std::vector<mapping::CameraInput> images;
    std::vector<mapping::RangeInput> ranges;
    if (image && cf.T_world_sensor && cf.body) images.push_back({0, *image, *cf.T_world_sensor});
    if (metres && df.T_world_sensor && df.body)
      ranges.push_back({0, metres->metres, *df.T_world_sensor});
    if (images.empty() && ranges.empty()) continue;
    mapping::MapFrame frame;
    frame.index = cf.index;
    frame.body = images.empty() ? *df.body : *cf.body;  // both the robot at one instant
    frame.images = images;
    frame.ranges = ranges;
    if (Status s = (*builder)->update(frame); !s) {
      std::fprintf(stderr, "frame %zu: %s\n", f, s.message().c_str());
      if ((*builder)->device_lost()) return 3;
      continue;  // refused: the maps are as they were
    }
    ++mapped;
  }
  mapping::MapRequest want;
  want.occupancy = want.heights = true;
  if (Status s = (*builder)->fetch(want); !s) return fail(s.message());
  const mapping::MapOutputs& maps = (*builder)->outputs();
  // [/api-example]
  const std::filesystem::path out(argv[3]);
  std::filesystem::create_directories(out);
  Status written = write_height_map((out / "height.yaml").string(), maps.heights);
  if (written) written = write_occupancy_map((out / "occupancy.yaml").string(), maps.occupancy);
  if (!written) return fail(written.message());
  std::printf("%zu frames mapped on %s\n", mapped, (*builder)->label().c_str());

  // A plan across the maps: unknown cells are floor to walk on, the robot stands at the start.
  const double sx = argc == 8 ? std::atof(argv[4]) : -1.5, sy = argc == 8 ? std::atof(argv[5]) : 0;
  const double gx = argc == 8 ? std::atof(argv[6]) : 1.5, gy = argc == 8 ? std::atof(argv[7]) : 0;
  planner::PlannerOptions options;
  options.epsilon = 2.0;
  const planner::Stance start =
      planner::stance_at(sx, sy, 0, planner::Foot::Left, robot->stance_width);
  const planner::Stance goal =
      planner::stance_at(gx, gy, 0, planner::Foot::Left, robot->stance_width);
  loop::Soles soles;
  soles.pose = {start.left, start.right};
  OccupancyGrid view_occupancy;
  HeightMap view_heights;
  if (Status s = loop::make_planner_view({}, *robot, options, maps.occupancy, &maps.heights, soles,
                                         0.0, view_occupancy, view_heights);
      !s)
    return fail(s.message());
  auto terrain = planner::Terrain::create(view_occupancy, view_heights);
  if (!terrain) return fail(terrain.message());
  auto planner = planner::FootstepPlanner::create(*robot, std::move(*terrain), options);
  if (!planner) return fail(planner.message());
  if (Status s = planner->set_goal(goal); !s) return fail(s.message());
  const planner::PlanResult plan = planner->plan(start);
  std::printf("plan: %zu steps, cost %.2f, %zu expansions%s\n", plan.steps.size(), plan.cost,
              plan.expansions, plan.status == planner::PlanStatus::Found ? "" : " (no plan)");
  return plan.status == planner::PlanStatus::Found ? 0 : 1;
}
