// `stepmap localize overhead`, `stepmap eval overhead` and `stepmap run overhead` (paper 001's
// ceiling camera): their options.
#include <memory>

#include "stepmap/apps/cli.h"
#include "stepmap/apps/overhead.h"
#include "stepmap/apps/run_overhead.h"

namespace stepmap::apps {

namespace {

void add_localize(CLI::App& app, Commands& commands) {
  auto o = std::make_shared<LocalizeOverheadOptions>();
  auto* localize_cmd = app.add_subcommand("localize", "Localize the robot from fixed cameras");
  localize_cmd->require_subcommand(1);
  auto* cmd = localize_cmd->add_subcommand(
      "overhead", "Head pose, feet and stance from an overhead image of the head markers");
  cmd->add_option("--image", o->image, "Overhead colour image")->required();
  cmd->add_option("--calib", o->calib, "Camera calibration")->required();
  cmd->add_option("--floor", o->floor, "Floor pose (stepmap calibrate floor; default: --calib's)");
  cmd->add_option("--robot", o->robot, "nao or a robot YAML")->capture_default_str();
  cmd->add_option("--robot-log", o->robot_log, "robot.csv with the legs' encoder angles");
  cmd->add_option("--time", o->time, "The image's time on robot.csv's clock [s]")
      ->check(finite_in(0, 1e9));
  cmd->add_option("--support", o->support, "left|right (default: robot.csv's, else left)");
  cmd->add_option("--correction", o->correction,
                  "Foot correction (stepmap eval overhead --correction-out)");
  cmd->add_flag("--no-parallax", o->no_parallax, "Take the markers at the floor (no eq. 5)");
  cmd->add_option("--classes", o->classes,
                  "Colour classes 'target' and 'obstacle' (default: built in)");
  cmd->add_option("--target-height", o->target_height, "Height of the target's blob centre [m]")
      ->capture_default_str()
      ->check(finite_in(0, 100));
  cmd->add_option("--depth", o->depth, "Overhead depth image (16-bit PNG)");
  cmd->add_option("--depth-calib", o->depth_calib,
                  "The depth camera's calibration with its floor pose");
  cmd->add_option("--grid", o->grid, "Obstacle map grid x0,y0,width_m,height_m,res")
      ->capture_default_str();
  cmd->add_option("--obstacle-height", o->obstacle_height,
                  "Cells whose top is higher are obstacles [m]")
      ->capture_default_str()
      ->check(finite_in(0, 100));
  cmd->add_option("--map-out", o->map_out, "Write the obstacle map (map_server YAML + PGM)");
  commands.add(cmd, [o] { return run_localize_overhead(*o); });
}

void add_eval(CLI::App& app, Commands& commands) {
  auto o = std::make_shared<EvalOverheadOptions>();
  auto* eval_cmd = app.add_subcommand("eval", "Evaluations in simulation against the truth");
  eval_cmd->require_subcommand(1);
  auto* cmd = eval_cmd->add_subcommand(
      "overhead", "Paper 001's footstep localization trials: errors with and without corrections");
  cmd->add_option("--trials", o->trials, "Trials per support foot")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1000u));
  cmd->add_option("--seed", o->seed, "First evaluated seed")
      ->capture_default_str()
      ->check(whole_number());
  cmd->add_option("--calibration-seed", o->calibration_seed,
                  "First seed of the compliance correction's trials")
      ->capture_default_str()
      ->check(whole_number());
  cmd->add_flag("--true-calibration", o->true_calibration,
                "Use the simulator's camera instead of calibrating it");
  cmd->add_option("--json", o->json, "Write every trial and the table");
  cmd->add_option("--correction-out", o->correction_out, "Write the calibrated foot correction");
  commands.add(cmd, [o] { return run_eval_overhead(*o); });
}

void add_run(CLI::App& app, Commands& commands) {
  auto o = std::make_shared<RunOverheadOptions>();
  auto* run_cmd = app.add_subcommand("run", "Closed-loop runs in simulation");
  run_cmd->require_subcommand(1);
  auto* cmd = run_cmd->add_subcommand(
      "overhead", "Paper 001's NAO walking to a moving ball, localized from the ceiling camera");
  cmd->add_option("--seed", o->seed, "Noise seed")->capture_default_str()->check(whole_number());
  cmd->add_option("--max-steps", o->max_steps, "Give up after")
      ->capture_default_str()
      ->check(whole_number(1));
  cmd->add_option("--epsilon", o->epsilon, "Planner heuristic weight")
      ->capture_default_str()
      ->check(finite_in(1, 1e6));
  cmd->add_option("--margin", o->margin, "Obstacle safety margin [m]")
      ->capture_default_str()
      ->check(finite_in(0, 10));
  cmd->add_flag("--true-calibration", o->true_calibration,
                "Use the simulator's camera instead of calibrating it");
  cmd->add_option("--expansions", o->expansions,
                  "Plan with this many expansions per replan instead of the "
                  "deadline (reproducible runs)")
      ->check(whole_number());
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  commands.add(cmd, [o] { return run_overhead(*o); });
}

}  // namespace

void add_overhead_commands(CLI::App& app, Commands& commands) {
  add_localize(app, commands);
  add_eval(app, commands);
  add_run(app, commands);
}

}  // namespace stepmap::apps
