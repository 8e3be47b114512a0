// `stepmap sim` end to end: the recording it writes opens with the project's own readers, the
// same seed gives the same bytes, the mocap (through the rigid-body fit, the pose history and the
// clock offset the truth states) puts each sensor where its truth trajectory says, and the
// walking head follows its footsteps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "stepmap/core/recording.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/pose_history.h"
#include "stepmap/localize/rigid_body.h"
#include "stepmap/sim/mocap_sim.h"
#include "stepmap/sim/walk.h"

#include "stepmap/tests/cli.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

using test::run_stepmap;

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(SimRecording, DeterministicAndConsistentWithItsTruth) {
  const fs::path a = fs::temp_directory_path() / "stepmap_sim_a",
                 b = fs::temp_directory_path() / "stepmap_sim_b",
                 c = fs::temp_directory_path() / "stepmap_sim_c";
  for (const auto& d : {a, b, c}) fs::remove_all(d);
  for (const auto& [dir, seed] : {std::pair{a, 5}, std::pair{b, 5}, std::pair{c, 6}}) {
    const auto [status, output] = run_stepmap("sim --scene lab-dynamic --frames 6 --seed " +
                                              std::to_string(seed) + " --out " + dir.string());
    ASSERT_EQ(status, 0) << output;
  }
  // Same seed: every file identical. Another seed: the noisy files differ.
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), a);
    ASSERT_TRUE(fs::exists(b / relative)) << relative;
    EXPECT_EQ(bytes_of(entry.path()), bytes_of(b / relative)) << relative;
    ++files;
  }
  EXPECT_GT(files, 30u);
  EXPECT_NE(bytes_of(a / "head_camera" / "000002.png"), bytes_of(c / "head_camera" / "000002.png"));
  EXPECT_NE(bytes_of(a / "mocap.trc"), bytes_of(c / "mocap.trc"));

  auto recording = open_recording(a.string());
  ASSERT_TRUE(recording.ok()) << recording.message();
  ASSERT_EQ(recording->frames.at("head_camera").size(), 6u);
  ASSERT_EQ(recording->frames.at("tof").size(), 6u);
  ASSERT_TRUE(recording->has_robot);

  // Mocap -> body pose at each camera frame -> T_body_sensor -> the sensor, against truth.
  std::ifstream clocks_file(a / "truth" / "clocks.json");
  const auto clocks = nlohmann::json::parse(clocks_file);
  for (const std::string sensor : {"head_camera", "tof"}) {
    const SensorEntry* entry = recording->sensor(sensor);
    ASSERT_NE(entry, nullptr);
    const MocapBody* body = recording->body(entry->body);
    ASSERT_NE(body, nullptr);
    ASSERT_TRUE(body->T_body_sensor.has_value());
    localize::PoseHistoryOptions options;
    options.capacity = 10000;
    options.sensor_to_mocap_offset_s =
        clocks["sensors"][sensor]["sensor_to_mocap_offset_s"].get<double>();
    options.max_gap_s = 0.02;
    localize::PoseHistory history(options);
    const MocapTrial& trial = recording->mocap.trial;
    const auto columns = localize::marker_columns(*body, trial);
    for (std::size_t f = 0; f < trial.frame_count(); ++f) {
      auto fit = localize::fit_body_in_frame(*body, trial, columns, f);
      if (fit) {
        ASSERT_TRUE(history.push(trial.times[f], fit->T_world_body).ok());
      }
    }
    auto truth = read_tum_trajectory((a / "truth" / (sensor + ".txt")).string());
    ASSERT_TRUE(truth.ok()) << truth.message();
    const auto& frames = recording->frames.at(sensor);
    ASSERT_EQ(truth->size(), frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      EXPECT_DOUBLE_EQ(truth->at(k).t, frames[k].t);
      auto pose = history.at_sensor_time(frames[k].t);
      if (!pose) continue;  // an occlusion gap: skipped, as the mapping path would
      const Pose estimate = *pose * *body->T_body_sensor;
      const double dt = (estimate.translation() - truth->at(k).pose.translation()).norm();
      const double dr =
          Eigen::AngleAxisd(estimate.linear().transpose() * truth->at(k).pose.linear()).angle() *
          180 / std::numbers::pi;
      EXPECT_LT(dt, 0.0015) << sensor << " frame " << k;
      EXPECT_LT(dr, 0.3) << sensor << " frame " << k;
    }
  }
  for (const auto& d : {a, b, c}) fs::remove_all(d);

  const auto [bad_status, bad_output] = run_stepmap(
      "sim --scene nowhere --out " + (fs::temp_directory_path() / "stepmap_sim_bad").string());
  EXPECT_EQ(bad_status, 2);  // an unknown scene
  EXPECT_NE(bad_output.find("nowhere"), std::string::npos) << bad_output;
}

TEST(SimWalk, TheHeadFollowsTheFootsteps) {
  auto scene = sim::load_scene("lab");
  ASSERT_TRUE(scene.ok());
  auto robot = robot_preset("hrp2");
  ASSERT_TRUE(robot.ok());
  const sim::WalkParameters parameters = sim::walk_parameters_for(*robot);
  auto walk = sim::ScriptedWalk::plan(*scene, *robot, parameters);
  ASSERT_TRUE(walk.ok()) << walk.message();
  const auto& steps = walk->steps();
  ASSERT_GT(steps.size(), 10u);
  // Feet alternate, land one cycle apart, at most 2 step lengths apart along the path.
  for (std::size_t k = 3; k < steps.size(); ++k) {
    EXPECT_NE(steps[k].left, steps[k - 1].left);
    EXPECT_NEAR(steps[k].t - steps[k - 1].t, robot->step_cycle_s, 1e-12);
  }
  for (std::size_t k = 2; k < steps.size(); ++k) {
    std::size_t previous = k - 1;  // this foot's previous landing
    while (steps[previous].left != steps[k].left) --previous;
    EXPECT_LE(std::hypot(steps[k].x - steps[previous].x, steps[k].y - steps[previous].y),
              2 * parameters.step_length + 1e-9);
  }
  double max_sway = 0;
  for (double t = 0; t < walk->duration(); t += 0.01) {
    const Pose head = walk->head_at(t);
    const Eigen::Vector3d mid =
        0.5 * (walk->foot_at(t, true).translation() + walk->foot_at(t, false).translation());
    const double lateral = head.translation().y() - mid.y();  // the path runs along x
    max_sway = std::max(max_sway, std::abs(lateral));
    EXPECT_LE(std::abs(lateral), parameters.sway + 1e-9) << t;
    EXPECT_LE(std::abs(head.translation().x() - mid.x()), 1e-9) << t;
    EXPECT_NEAR(head.translation().z(), walk->head_height(), parameters.bob + 1e-9) << t;
    // The legs reach every sole pose of the walk.
    EXPECT_TRUE(walk->leg_angles_at(t, true).ok()) << t;
    EXPECT_TRUE(walk->leg_angles_at(t, false).ok()) << t;
    // The sway leans over the support foot.
    if (t > 0.1 && t < walk->duration() - robot->step_cycle_s) {
      const Pose support = walk->foot_at(t, walk->left_support_at(t));
      if (std::abs(lateral) > 0.01) {
        EXPECT_GT(lateral * (support.translation().y() - mid.y()), 0) << t;
      }
    }
  }
  EXPECT_GT(max_sway, 0.9 * parameters.sway);
}

}  // namespace
}  // namespace stepmap

namespace stepmap {
namespace {

// The scripted walks of the embedded scenes never put a foot inside an object, and every
// mocap body has four markers at least 15 cm from their centroid, all at distinct distances.
TEST(SimWalk, EmbeddedWalksStayClearAndBodiesAreWellShaped) {
  for (const std::string& name : sim::embedded_scene_names()) {
    auto scene = sim::load_scene(name);
    ASSERT_TRUE(scene.ok());
    auto robot = robot_preset(scene->overhead ? "nao" : "hrp2");
    ASSERT_TRUE(robot.ok());
    auto walk = sim::ScriptedWalk::plan(*scene, *robot, sim::walk_parameters_for(*robot));
    ASSERT_TRUE(walk.ok());
    for (const sim::Footstep& step : walk->steps()) {
      for (const sim::SceneObject& object : scene->objects) {
        if (object.planar() || !object.path.empty()) continue;
        // The sole's centre at least half a foot length outside the object's bounding circle.
        double radius = 0;
        for (const auto& p : object.parts) {
          radius = std::max(radius, std::hypot(std::abs(p.centre.x()) + p.size.x() / 2,
                                               std::abs(p.centre.y()) + p.size.y() / 2));
        }
        const double d = std::hypot(step.x - object.x, step.y - object.y);
        // Stairs' origin is at the first riser: their footprint lies ahead of it.
        if (object.kind == sim::ObjectKind::kStairs) {
          const double along = (step.x - object.x) * std::cos(object.yaw) +
                               (step.y - object.y) * std::sin(object.yaw);
          EXPECT_LT(along, -robot->foot_length / 2 + 1e-9) << name << ": a foot on the stairs";
        } else {
          EXPECT_GT(d, radius * 0.5 + robot->foot_length / 2)
              << name << ": a foot inside " << object.name;
        }
      }
    }
  }
  const MocapBody tree = sim::marker_tree("b", "b");
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& m : tree.markers_in_body) centroid += m / 4.0;
  std::vector<double> distances;
  for (const auto& m : tree.markers_in_body) distances.push_back((m - centroid).norm());
  for (std::size_t i = 0; i < distances.size(); ++i) {
    EXPECT_GE(distances[i], 0.15);
    for (std::size_t j = i + 1; j < distances.size(); ++j)
      EXPECT_GT(std::abs(distances[i] - distances[j]), 0.005);
  }
}

}  // namespace
}  // namespace stepmap
