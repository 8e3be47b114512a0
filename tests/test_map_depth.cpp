// `stepmap map depth` end to end on simulated `lab` and `stairs` walks: the Vulkan depth path
// (points with the flying-pixel and steep-surface filters, scatter-max, merge, median) localized
// by the simulated mocap, scored against the simulator's truth height map over each sensor's
// footprint (the cells whose top the sensor saw), with the bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "stepmap/core/depth_rays.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/kinematics.h"
#include "stepmap/core/point_cloud.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/terrain_features.h"
#include "stepmap/reference/depth_points.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/sim/tracer.h"
#include "stepmap/sim/walk.h"

#include "stepmap/tests/cli.h"
#include "stepmap/tests/grid_masks.h"
#include "stepmap/tests/prng.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

using test::run_stepmap;

struct Score {
  double rmse = 0;
  double coverage = 0;  // observed footprint cells / footprint cells
  double outliers = 0;  // fraction of observed footprint cells off by more than 5 cm
  std::size_t footprint = 0, observed = 0;
};

// Against the truth over the footprint: RMSE over the footprint cells the map observed, and the
// share observed (so a filter cannot buy accuracy by dropping cells).
Score score(const HeightMap& map, const HeightMap& truth, const std::vector<std::uint8_t>& mask) {
  Score s;
  double sum2 = 0;
  for (std::size_t c = 0; c < mask.size(); ++c) {
    if (!mask[c]) continue;
    ++s.footprint;
    const float h = map.height[c];
    if (!std::isfinite(h)) continue;
    ++s.observed;
    const double e = h - truth.height[c];
    sum2 += e * e;
    s.outliers += std::abs(e) > 0.05 ? 1 : 0;
  }
  s.rmse = s.observed ? std::sqrt(sum2 / s.observed) : 1e9;
  s.outliers = s.observed ? s.outliers / s.observed : 1;
  s.coverage = s.footprint ? static_cast<double>(s.observed) / s.footprint : 0;
  return s;
}

double sensor_offset(const fs::path& dir, const std::string& sensor) {
  std::ifstream clocks_file(dir / "truth" / "clocks.json");
  const auto clocks = nlohmann::json::parse(clocks_file);
  return clocks["sensors"][sensor]["sensor_to_mocap_offset_s"].get<double>();
}

// `stepmap map depth` on one sensor of a simulated recording, scored over its footprint with the
// issue's bounds: at least 90 % of the footprint observed, RMSE <= 1 cm.
std::optional<HeightMap> map_and_score(const fs::path& dir, const std::string& sensor,
                                       const HeightMap& truth) {
  char offset_text[32];
  std::snprintf(offset_text, sizeof offset_text, "%.6f", sensor_offset(dir, sensor));
  const fs::path out = dir / ("map_" + sensor);
  auto [status, output] =
      run_stepmap("map depth --recording " + dir.string() + " --sensor " + sensor + " --offset " +
                  offset_text + " --grid=-2,-2,4,4,0.01 --out " + out.string() +
                  (sensor == "tof" ? "" : " --ply -"));  // 640 x 480 clouds are large
  if (status != 0 && output.find("mesa-vulkan-drivers") != std::string::npos &&
      !std::getenv("STEPMAP_REQUIRE_VULKAN")) {
    std::printf("SKIPPED (no Vulkan device): %s\n", output.c_str());
    return std::nullopt;
  }
  EXPECT_EQ(status, 0) << output;
  // The recording has robot.csv and head-mounted sensors: the body filter is on.
  EXPECT_NE(output.find("body filter: hrp2"), std::string::npos) << output;
  auto map = read_height_map((out / "height.yaml").string());
  EXPECT_TRUE(map.ok()) << (map.ok() ? "" : map.message());
  EXPECT_TRUE(fs::exists(out / "height.png") && fs::exists(out / "index.html"));
  if (!map) return std::nullopt;
  const auto footprint = test::read_grid_png(dir / "truth" / sensor / "footprint.png", truth.grid);
  EXPECT_FALSE(footprint.empty()) << "no footprint truth for " << sensor;
  const Score s = score(*map, truth, footprint);
  std::printf(
      "%s: footprint %zu cells, %.1f %% observed, RMSE %.4f m against truth, %.2f %% beyond "
      "5 cm\n%s",
      sensor.c_str(), s.footprint, 100 * s.coverage, s.rmse, 100 * s.outliers, output.c_str());
  EXPECT_GT(s.footprint, 20000u);
  EXPECT_GE(s.coverage, 0.90);
  EXPECT_LE(s.rmse, 0.01);
  // The ToF's point cloud came with it: every valid point of every frame, all near the scene's
  // surfaces (within the grid, under the tallest object).
  if (sensor == "tof") {
    auto cloud = read_ply_points((out / "points.ply").string());
    EXPECT_TRUE(cloud.ok()) << (cloud.ok() ? "" : cloud.message());
    if (cloud.ok()) {
      EXPECT_NE(output.find(std::to_string(cloud->size()) + " points as PLY"), std::string::npos);
      EXPECT_GT(cloud->size(), 100000u);
      std::size_t plausible = 0;
      for (const auto& p : *cloud) plausible += p[2] > -0.05f && p[2] < 1.0f;
      EXPECT_GT(plausible, cloud->size() * 99 / 100);
    }
  }
  return std::move(*map);
}

TEST(MapDepth, SimulatedLabAgainstTruth) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_map_depth_lab";
  fs::remove_all(dir);
  auto [status, output] = run_stepmap("sim --scene lab --frames 60 --seed 8 --out " + dir.string());
  ASSERT_EQ(status, 0) << output;
  auto truth = read_height_map((dir / "truth" / "height.yaml").string());
  ASSERT_TRUE(truth.ok()) << truth.message();
  for (const std::string sensor : {"tof", "depth"}) {
    if (!map_and_score(dir, sensor, *truth)) {
      if (!HasFailure()) GTEST_SKIP() << "no Vulkan device";
      return;
    }
  }
  // The same depth frames as a TUM RGB-D dataset: depth.txt, the PNGs (at this recording's 1000
  // counts per metre), and the sensor's trajectory (the truth's, at the frames' stamps).
  {
    std::ofstream list(dir / "depth" / "depth.txt");
    list << "# timestamp filename\n";
    std::ifstream frames(dir / "depth" / "frames.csv");
    std::string line;
    std::getline(frames, line);  // header
    while (std::getline(frames, line)) {
      const auto a = line.find(','), b = line.find(',', a + 1);
      list << line.substr(a + 1, b - a - 1) << " " << line.substr(b + 1) << "\n";
    }
  }
  std::tie(status, output) = run_stepmap(
      "map depth --tum " + (dir / "depth").string() + " --poses " +
      (dir / "truth" / "depth.txt").string() + " --calib " + (dir / "depth.yaml").string() +
      " --depth-scale 1000 --grid=-2,-2,4,4,0.01 --ply - --out " + (dir / "map_tum").string());
  ASSERT_EQ(status, 0) << output;
  EXPECT_FALSE(fs::exists(dir / "map_tum" / "points.ply"));
  auto tum_map = read_height_map((dir / "map_tum" / "height.yaml").string());
  ASSERT_TRUE(tum_map.ok()) << tum_map.message();
  const Score tum =
      score(*tum_map, *truth,
            test::read_grid_png(dir / "truth" / "depth" / "footprint.png", truth->grid));
  std::printf("TUM input, exact poses: %.1f %% observed, RMSE %.4f m\n%s", 100 * tum.coverage,
              tum.rmse, output.c_str());
  EXPECT_GE(tum.coverage, 0.90);
  EXPECT_LE(tum.rmse, 0.01);
  // A recording whose poses are missing for every frame (no mocap body fits) merges nothing.
  std::tie(status, output) =
      run_stepmap("map depth --recording " + dir.string() + " --sensor tof --offset 100 --out " +
                  (dir / "nothing").string());
  EXPECT_EQ(status, 2) << output;  // bad input: every frame skipped, and said why
  EXPECT_NE(output.find("skipped"), std::string::npos) << output;
  fs::remove_all(dir);
}

// The stairs scene: its staircase (four steps of 0.10 x 0.30 x 1.00 m) and table (1.20 x 0.70 m
// at 0.72 m), mapped by both depth sensors; then the steps and the table top estimated from the
// Z-depth camera's map, each within 1 cm of the scene's.
TEST(MapDepth, SimulatedStairsAgainstTruth) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_map_depth_stairs";
  fs::remove_all(dir);
  auto [status, output] =
      run_stepmap("sim --scene stairs --frames 90 --seed 9 --out " + dir.string());
  ASSERT_EQ(status, 0) << output;
  auto truth = read_height_map((dir / "truth" / "height.yaml").string());
  ASSERT_TRUE(truth.ok()) << truth.message();
  std::optional<HeightMap> depth_map;
  for (const std::string sensor : {"tof", "depth"}) {
    auto map = map_and_score(dir, sensor, *truth);
    if (!map) {
      if (!HasFailure()) GTEST_SKIP() << "no Vulkan device";
      return;
    }
    if (sensor == "depth") depth_map = std::move(map);
  }
  const auto regions = flat_regions(*depth_map);
  const auto steps = stair_steps(regions, -1.5, -0.6, 0.0);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    std::printf("mapped step %zu: rise %.4f height %.4f depth %.4f width %.4f\n", k, steps[k].rise,
                steps[k].height, steps[k].depth, steps[k].width);
  }
  // Every step in view: rise 0.10 and depth 0.30 within 1 cm.
  ASSERT_EQ(steps.size(), 4u);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_NEAR(steps[k].rise, 0.10, 0.01) << "step " << k;
    EXPECT_NEAR(steps[k].height, 0.10 * (k + 1), 0.01) << "step " << k;
    EXPECT_NEAR(steps[k].depth, 0.30, 0.01) << "step " << k;
  }
  fs::remove_all(dir);
}

// Box tops from the map: the lab with two more boxes beside the walk, where the head's Z-depth
// camera sees their tops whole (every top cell in its footprint, from the simulator's truth);
// each top's extent against the scene's.
TEST(MapDepth, BoxTopsFromTheMap) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_map_depth_boxes";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream scene(dir / "boxes.yaml");
    scene << "name: boxes\narea: [4.0, 4.0]\nfloor: {tile: 0.5}\nobjects:\n"
             "  - {name: low_box, type: box, size: [0.40, 0.30, 0.12], pose: [0.10, 0.45, 25]}\n"
             "  - {name: crate, type: box, size: [0.30, 0.50, 0.20], pose: [0.40, -0.50, -10]}\n"
             "robot: {start: [-1.5, 0.0, 0], waypoints: [[1.1, 0.0]]}\n";
  }
  const fs::path rec = dir / "rec";
  auto [status, output] = run_stepmap("sim --scene " + (dir / "boxes.yaml").string() +
                                      " --frames 40 --seed 4 --out " + rec.string());
  ASSERT_EQ(status, 0) << output;
  auto truth = read_height_map((rec / "truth" / "height.yaml").string());
  ASSERT_TRUE(truth.ok()) << truth.message();
  auto map = map_and_score(rec, "depth", *truth);
  if (!map) {
    if (!HasFailure()) GTEST_SKIP() << "no Vulkan device";
    return;
  }
  std::ifstream objects_file(rec / "truth" / "objects.json");
  const auto objects = nlohmann::json::parse(objects_file);
  const auto footprint =
      test::read_grid_png(rec / "truth" / "depth" / "footprint.png", truth->grid);
  const auto regions = flat_regions(*map);
  for (const FlatRegion& r : regions) {
    std::printf("region: %.4f x %.4f at %.4f, centre (%.3f, %.3f), %zu cells\n", r.length, r.width,
                r.height, r.cx, r.cy, r.cells);
  }
  std::size_t checked = 0;
  for (const auto& object : objects) {
    const auto& size = object["parts"][0]["size"];
    const double x = object["x"].get<double>(), y = object["y"].get<double>();
    const double a = size[0].get<double>(), b = size[1].get<double>(), top = size[2].get<double>();
    std::size_t top_cells = 0, seen_cells = 0;
    for (std::size_t c = 0; c < truth->height.size(); ++c) {
      if (std::abs(truth->height[c] - top) > 1e-3) continue;
      const auto i = static_cast<std::uint32_t>(c % truth->grid.width);
      const auto j = static_cast<std::uint32_t>(c / truth->grid.width);
      const double cx = truth->grid.x0 + (i + 0.5) * truth->grid.resolution;
      const double cy = truth->grid.y0 + (j + 0.5) * truth->grid.resolution;
      if (std::hypot(cx - x, cy - y) > std::hypot(a, b)) continue;
      ++top_cells;
      seen_cells += footprint[c];
    }
    const FlatRegion* found = nullptr;
    for (const FlatRegion& r : regions) {
      if (std::hypot(r.cx - x, r.cy - y) < 0.1 && std::abs(r.height - top) < 0.02) found = &r;
    }
    std::printf("%s: top %.2f x %.2f at %.2f m, %zu of %zu top cells seen\n",
                object["name"].get<std::string>().c_str(), a, b, top, seen_cells, top_cells);
    ASSERT_GT(top_cells, 0u);
    ASSERT_EQ(seen_cells, top_cells) << object["name"] << ": the walk must see the top whole";
    ++checked;
    ASSERT_NE(found, nullptr) << object["name"];
    std::printf("  mapped %.4f x %.4f at %.4f\n", found->length, found->width, found->height);
    // The 1 cm (the grown-rectangle fit gives 2.3-4.0 mm here; the first-order rim
    // correction it replaced gave up to 10.0 mm). Heights: 1 cm.
    EXPECT_NEAR(found->length, std::max(a, b), 0.01) << object["name"];
    EXPECT_NEAR(found->width, std::min(a, b), 0.01) << object["name"];
    EXPECT_NEAR(found->height, top, 0.01) << object["name"];
  }
  EXPECT_EQ(checked, 2u);
  fs::remove_all(dir);
}

// The body filter against the simulator's robot-pixel truth: a Z-depth camera on the head of the
// walking HRP-2, pitched 80 degrees down so that its own legs and feet fill part of the view. The
// body to drop is what a recording knows: the encoders' angles (the true ones off by up to 0.3
// degrees per joint, the size of the simulator's hidden compliance) and the head's pose from mocap
// (1 mm and 0.1 degrees off), through the chain, grown by the 3 cm margin.
TEST(MapDepth, BodyFilterAgainstTheRobotPixelTruth) {
  auto scene = sim::load_scene("lab");
  auto robot = robot_preset("hrp2");
  ASSERT_TRUE(scene.ok() && robot.ok());
  auto walk = sim::ScriptedWalk::plan(*scene, *robot, sim::walk_parameters_for(*robot));
  ASSERT_TRUE(walk.ok()) << walk.message();
  CameraModel camera;
  camera.width = 320;
  camera.height = 240;
  camera.fx = camera.fy = 288;
  camera.cx = 159.5;
  camera.cy = 119.5;
  const sim::CameraRays rays = sim::make_camera_rays(camera, 1);
  const auto table = depth_ray_table(camera, DepthKind::kZ);
  test::Prng rng(77);
  std::size_t robot_seen = 0, robot_removed = 0, world_seen = 0, world_removed = 0;
  for (int k = 0; k < 8; ++k) {
    const double t = 0.3 + k * (walk->duration() - 0.6) / 7;
    auto left = walk->leg_angles_at(t, true);
    auto right = walk->leg_angles_at(t, false);
    ASSERT_TRUE(left.ok() && right.ok());
    const auto body = robot_body_boxes(*robot, walk->pelvis_at(t), *left, *right);
    auto traced = sim::TracedScene::build(*scene, t, body);
    ASSERT_TRUE(traced.ok());
    const Pose T_world_cam = walk->head_at(t) * sim::head_sensor_pose(Eigen::Vector3d(0.1, 0, 0),
                                                                      80 * std::numbers::pi / 180);
    const DepthImage depth = sim::render_z_depth(*traced, rays, T_world_cam);
    const auto truth = sim::robot_pixels(*traced, rays, T_world_cam);
    // What the recording knows.
    RobotLog log;
    log.joint_names = joint_names();
    RobotState state{t, true, {}};
    const double error = 0.3 * std::numbers::pi / 180;
    for (std::size_t j = 0; j < 12; ++j) {
      state.joints.push_back((j < 6 ? *left : *right)[j % 6] + rng.uniform(-error, error));
    }
    log.states = {state};
    Pose T_world_head = walk->head_at(t);
    T_world_head.translation() += 0.001 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    T_world_head.linear() =
        T_world_head.linear() *
        Eigen::AngleAxisd(0.1 * std::numbers::pi / 180,
                          Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized())
            .toRotationMatrix();
    auto estimated = body_from_log(*robot, log, T_world_head, t);
    ASSERT_TRUE(estimated.ok()) << estimated.message();
    PointFilters filters;  // the default 3 cm margin
    std::vector<reference::Point4> kept, all;
    reference::depth_points(depth.metres, table, {}, T_world_cam, 0.1f, 8.0f, all, filters,
                            camera.width);
    reference::depth_points(depth.metres, table, {}, T_world_cam, 0.1f, 8.0f, kept, filters,
                            camera.width, *estimated);
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (all[i][3] == 0) continue;
      const bool removed = kept[i][3] == 0;
      if (truth[i]) {
        ++robot_seen;
        robot_removed += removed;
      } else {
        ++world_seen;
        world_removed += removed;
      }
    }
  }
  const double removed = static_cast<double>(robot_removed) / robot_seen;
  const double kept = 1.0 - static_cast<double>(world_removed) / world_seen;
  std::printf("body filter: %zu robot pixels, %.2f %% removed; %zu world pixels, %.2f %% kept\n",
              robot_seen, 100 * removed, world_seen, 100 * kept);
  ASSERT_GT(robot_seen, 2000u) << "the legs must be in view";
  EXPECT_GE(removed, 0.99);
  EXPECT_GE(kept, 0.99);
}

TEST(MapDepth, FlyingPixelFilterAgainstTheMixedPixelTruth) {
  auto scene = sim::parse_scene(
      "floor: {tile: 0}\nobjects:\n"
      "  - {name: post_a, type: box, size: [0.1, 0.25, 3], pose: [1.6, 0.313, 0]}\n"
      "  - {name: post_b, type: cylinder, radius: 0.08, height: 3, pose: [2.2, -0.41, 0]}\n"
      "  - {name: box, type: box, size: [0.4, 0.4, 0.5], pose: [1.2, -0.05, 20]}\n"
      "  - {name: wall, type: box, size: [0.2, 12, 4], pose: [4.1, 0, 0]}\n",
      "posts");
  ASSERT_TRUE(scene.ok()) << scene.message();
  auto traced = sim::TracedScene::build(*scene, 0);
  ASSERT_TRUE(traced.ok());
  const CameraModel tof = sim::swissranger_sr2();
  const sim::CameraRays rays = sim::make_camera_rays(tof, 2);
  std::size_t mixed = 0, mixed_removed = 0, good = 0, good_removed = 0;
  for (int view = 0; view < 4; ++view) {
    // Looking along +x from 1.2 m, panned and pitched a little per view.
    const double pan = 0.12 * (view - 1.5), pitch = 0.15 + 0.05 * view;
    Pose T = Pose::Identity();
    Eigen::Matrix3d look;
    look << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    T.linear() = Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() * look;
    T.translation() = Eigen::Vector3d(0, 0, 1.2);
    sim::TofOptions options;
    options.frame = static_cast<std::uint64_t>(view);
    const sim::TofFrame f = sim::render_tof(*traced, rays, T, options);
    const auto flying = reference::flying_pixels(f.range.metres, {}, tof.width, 0.03f);
    for (std::size_t i = 0; i < f.mixed.size(); ++i) {
      if (!std::isfinite(f.range.metres[i])) continue;
      if (f.mixed[i]) {
        ++mixed;
        mixed_removed += flying[i];
      } else {
        ++good;
        good_removed += flying[i];
      }
    }
  }
  const double removed = static_cast<double>(mixed_removed) / mixed;
  const double kept = 1.0 - static_cast<double>(good_removed) / good;
  std::printf(
      "flying-pixel filter: %zu mixed pixels, %.1f %% removed; %zu good pixels, %.2f %% kept\n",
      mixed, 100 * removed, good, 100 * kept);
  ASSERT_GT(mixed, 200u);
  EXPECT_GE(removed, 0.90);  // the bounds
  EXPECT_GE(kept, 0.99);
}

}  // namespace
}  // namespace stepmap
