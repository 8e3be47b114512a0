// `stepmap map depth|camera` and `stepmap segment learn`: their options.
#include <memory>

#include "stepmap/apps/cli.h"
#include "stepmap/apps/map_camera.h"
#include "stepmap/apps/map_depth.h"

namespace stepmap::apps {

namespace {

void add_map_depth(CLI::App& map, Commands& commands) {
  auto o = std::make_shared<MapDepthOptions>();
  auto* cmd = map.add_subcommand("depth", "Height map from a depth or ToF sensor (Vulkan)");
  cmd->add_option("--recording", o->recording, "Recording folder");
  cmd->add_option("--tum", o->tum, "TUM RGB-D folder (depth.txt) instead of a recording");
  cmd->add_option("--poses", o->poses, "TUM trajectory (default: DIR/groundtruth.txt)");
  cmd->add_option("--calib", o->calib, "Depth camera calibration (TUM input)");
  cmd->add_option("--depth-scale", o->depth_scale, "TUM depth counts per metre")
      ->capture_default_str()
      ->check(finite_positive(1e9));
  cmd->add_option("--sensor", o->sensor, "Sensor name (default: the first tof or depth)");
  cmd->add_option("--grid", o->grid, "x0,y0,width_m,height_m,res")->capture_default_str();
  cmd->add_option("--offset", o->offset, "Sensor-to-mocap clock offset [s]")
      ->capture_default_str()
      ->check(finite_number());
  cmd->add_option("--near", o->near, "Nearest valid range [m]")
      ->capture_default_str()
      ->check(finite_in(0, 1000));
  cmd->add_option("--far", o->far, "Farthest valid range [m]")
      ->capture_default_str()
      ->check(finite_positive(1000));
  cmd->add_flag("--cumulative", o->cumulative,
                "Keep each cell's maximum instead of its newest value");
  cmd->add_option("--median", o->median, "Median window: 0 none, 1 3x3, 2 5x5")
      ->capture_default_str()
      ->check(CLI::Range(0, 2));
  cmd->add_option("--flying", o->flying_jump,
                  "Flying-pixel filter jump, relative (default 0.03 for ToF, 0 = off)")
      ->check(finite_in(0, 1000));
  cmd->add_option("--max-slope", o->max_slope_deg,
                  "Drop points on surfaces steeper than this [deg]; 90 keeps all")
      ->capture_default_str()
      ->check(finite_positive(90));
  cmd->add_option("--robot", o->robot, "hrp2, nao or a robot YAML (body filter)")
      ->capture_default_str();
  cmd->add_option("--body-margin", o->body_margin, "Body filter margin around each box [m]")
      ->capture_default_str()
      ->check(finite_in(0, 100));
  cmd->add_flag("!--no-body-filter", o->body_filter, "Keep the points on the robot's own body");
  cmd->add_option("--ply", o->ply,
                  "World point cloud (binary PLY; default OUT/points.ply, - for none)");
  cmd->add_option("--device", o->device, "Vulkan device: index or name substring");
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  commands.add(cmd, [o] { return run_map_depth(*o); });
}

void add_map_camera(CLI::App& map, Commands& commands) {
  auto o = std::make_shared<MapCameraOptions>();
  auto* cmd = map.add_subcommand(
      "camera", "Floor mosaic, obstacles, blobs and occupancy grid from a head camera (Vulkan)");
  cmd->add_option("--recording", o->recording, "Recording folder")->required();
  cmd->add_option("--sensor", o->sensor, "Camera name (default: the first)");
  cmd->add_option("--classes", o->classes, "Colour thresholds (stepmap segment learn)");
  cmd->add_option("--grid", o->grid, "x0,y0,width_m,height_m,res")->capture_default_str();
  cmd->add_option("--time-offset", o->time_offset,
                  "Sensor-to-mocap clock offset [s], or auto (estimated from the frames)")
      ->capture_default_str();
  cmd->add_option("--time-offset-range", o->time_offset_range, "auto searches 0 +- this [s]")
      ->capture_default_str()
      ->check(finite_positive(1e6));
  cmd->add_option("--height", o->height_map,
                  "A height map of the room (map depth): auto leaves out what stands "
                  "on the floor");
  cmd->add_option("--occupancy-res", o->occupancy_resolution,
                  "Occupancy grid resolution [m] (default: the grid's)")
      ->check(finite_in(0, 1e6));
  cmd->add_option("--open", o->open, "Opening element size [cells]")
      ->capture_default_str()
      ->check(CLI::Range(1u, 63u));
  cmd->add_option("--robot", o->robot, "hrp2, nao or a robot YAML (feet mask)")
      ->capture_default_str();
  cmd->add_option("--body-margin", o->body_margin, "Feet mask margin [m]")
      ->capture_default_str()
      ->check(finite_in(0, 100));
  cmd->add_flag("!--no-feet-mask", o->body_mask, "Let the robot's own feet become obstacles");
  cmd->add_option("--device", o->device, "Vulkan device: index or name substring");
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  commands.add(cmd, [o] { return run_map_camera(*o); });
}

}  // namespace

void add_map_commands(CLI::App& app, Commands& commands) {
  auto* map_cmd = app.add_subcommand("map", "Build maps from a recording");
  map_cmd->require_subcommand(1);
  add_map_depth(*map_cmd, commands);
  add_map_camera(*map_cmd, commands);

  auto learn = std::make_shared<SegmentLearnOptions>();
  auto* segment_cmd = app.add_subcommand("segment", "Colour segmentation set-up");
  segment_cmd->require_subcommand(1);
  auto* learn_cmd = segment_cmd->add_subcommand("learn", "Colour thresholds from labelled samples");
  learn_cmd->add_option("--sample", learn->samples, "IMAGE:MASK:NAME (repeatable)")->required();
  learn_cmd->add_option("--trim", learn->trim, "Outlier fraction dropped per channel end")
      ->capture_default_str()
      ->check(finite_in(0, 0.5));
  learn_cmd->add_option("--margin", learn->margin, "Levels added around the kept range")
      ->capture_default_str()
      ->check(CLI::Range(0, 255));
  learn_cmd->add_option("--out", learn->out, "Thresholds file")->capture_default_str();
  commands.add(learn_cmd, [learn] { return run_segment_learn(*learn); });
}

}  // namespace stepmap::apps
