// The synthetic world against exact answers: scene files (and their errors), ray-cast depth and
// heights of known geometry, the ToF model's injected statistics, determinism, moving objects.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/sim/tracer.h"

namespace stepmap {
namespace {

using namespace stepmap::sim;

Scene one_box_scene() {
  auto scene = parse_scene(R"(name: one-box
area: [4, 4]
floor: {tile: 0}
objects:
  - {name: box, type: box, size: [0.4, 0.6, 0.5], pose: [1.0, 0.0, 0], colour: [200, 50, 50]}
)",
                           "one-box");
  EXPECT_TRUE(scene.ok()) << scene.message();
  return *scene;
}

CameraModel pinhole(std::uint32_t w, std::uint32_t h, double f) {
  CameraModel c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = f;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  return c;
}

// Looking straight down from (x, y, z): image x along world x, image y along world -y.
Pose looking_down(double x, double y, double z) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

TEST(SimScene, EmbeddedScenesParse) {
  for (const std::string& name : embedded_scene_names()) {
    auto scene = load_scene(name);
    ASSERT_TRUE(scene.ok()) << name << ": " << scene.message();
    EXPECT_EQ(scene->name, name);
    EXPECT_FALSE(scene->objects.empty());
    auto traced = TracedScene::build(*scene, 0.0);
    ASSERT_TRUE(traced.ok()) << traced.message();
    EXPECT_GT(traced->triangle_count(), 2u);
  }
  auto overhead = load_scene("overhead");
  ASSERT_TRUE(overhead.ok());
  ASSERT_TRUE(overhead->overhead.has_value());
  EXPECT_DOUBLE_EQ(overhead->overhead->height, 2.74);
  EXPECT_DOUBLE_EQ(overhead->area_x, 2.0);
}

// Where feet land is scored against object footprints: a box's rectangle (signed), a sphere's
// disc, a sole's closest approach.
TEST(SimScene, FootprintDistancesOfABoxAndABall) {
  sim::SceneObject box;
  box.x = 1.0;
  box.y = 2.0;
  box.parts.push_back(
      {sim::PrimitiveKind::kBox, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 0.3, 0.1)});
  EXPECT_NEAR(sim::footprint_distance(box, 0, {1.0, 2.0}), -0.1, 1e-12);
  EXPECT_NEAR(sim::footprint_distance(box, 0, {1.2, 2.0}), 0.1, 1e-12);
  EXPECT_NEAR(sim::footprint_distance(box, 0, {1.13, 2.19}), 0.05, 1e-12);
  box.yaw = std::numbers::pi / 2;  // turned: the long side now along x
  EXPECT_NEAR(sim::footprint_distance(box, 0, {1.2, 2.0}), 0.05, 1e-12);
  sim::SceneObject ball;
  ball.kind = sim::ObjectKind::kSphere;
  ball.parts.push_back(
      {sim::PrimitiveKind::kSphere, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.05, 0.05, 0.1)});
  EXPECT_NEAR(sim::footprint_distance(ball, 0, {0.1, 0.0}), 0.05, 1e-12);
  sim::Scene scene;
  scene.objects = {ball};
  // A 0.2 x 0.1 sole centred 0.25 m from the ball, heading toward it: its toe is 0.1 m short.
  EXPECT_NEAR(sim::sole_clearance(scene, 0, -0.25, 0, 0, 0.2, 0.1), 0.1, 1e-9);
  EXPECT_LT(sim::sole_clearance(scene, 0, -0.1, 0, 0, 0.2, 0.1), 0.0);
}

TEST(SimScene, BadScenesNameTheLineAndField) {
  auto unknown = parse_scene(
      "name: x\nobjects:\n  - {name: b, type: box, size: [1, 1, 1], pose: [0, 0, 0], colr: [1, 2, "
      "3]}\n",
      "x.yaml");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.message().find("x.yaml: line 3"), std::string::npos) << unknown.message();
  EXPECT_NE(unknown.message().find("unknown field 'colr'"), std::string::npos) << unknown.message();
  auto wrong_type = parse_scene(
      "objects:\n  - name: b\n    type: box\n    size: big\n    pose: [0, 0, 0]\n", "y.yaml");
  ASSERT_FALSE(wrong_type.ok());
  EXPECT_NE(wrong_type.message().find("line 4"), std::string::npos) << wrong_type.message();
  EXPECT_NE(wrong_type.message().find("'size'"), std::string::npos) << wrong_type.message();
  auto negative = parse_scene(
      "objects:\n  - {name: c, type: cylinder, radius: -0.1, height: 1, pose: [0, 0, 0]}\n",
      "z.yaml");
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(negative.message().find("'radius' must be positive"), std::string::npos)
      << negative.message();
  auto type = parse_scene("objects:\n  - {name: c, type: pyramid, pose: [0, 0, 0]}\n", "t.yaml");
  ASSERT_FALSE(type.ok());
  EXPECT_NE(type.message().find("unknown type 'pyramid'"), std::string::npos);
  auto twice = parse_scene(
      "objects:\n  - {name: a, type: box, size: [1, 1, 1], pose: [0, 0, 0]}\n  - {name: a, type: "
      "box, size: [1, 1, 1], pose: [2, 0, 0]}\n",
      "d.yaml");
  EXPECT_FALSE(twice.ok());
  auto path = parse_scene(
      "objects:\n  - {name: a, type: box, size: [1, 1, 1], pose: [0, 0, 0], path: [[1, 0, 0, 0], "
      "[0.5, 1, 0, 0]]}\n",
      "p.yaml");
  ASSERT_FALSE(path.ok());
  EXPECT_NE(path.message().find("times must increase"), std::string::npos);
  auto missing = load_scene("/nonexistent/scene.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("neither an embedded scene"), std::string::npos);
  auto malformed = parse_scene("objects: [\n", "m.yaml");
  EXPECT_FALSE(malformed.ok());
}

TEST(SimTracer, KnownDepthsOfABox) {
  const Scene scene = one_box_scene();
  auto traced = TracedScene::build(scene, 0);
  ASSERT_TRUE(traced.ok()) << traced.message();
  const CameraModel camera = pinhole(101, 81, 100);
  const CameraRays rays = make_camera_rays(camera);
  DepthOptions options;
  options.counts_per_metre = 1e6;  // no visible quantization here
  // Above the box's centre at 2 m: the top face (0.5 m high) is 1.5 m away; beside it, the floor.
  const DepthImage over_box = render_z_depth(*traced, rays, looking_down(1.0, 0.0, 2.0), options);
  EXPECT_NEAR(over_box.at(50, 40), 1.5f, 1e-5);
  const DepthImage over_floor =
      render_z_depth(*traced, rays, looking_down(-1.0, 0.0, 2.0), options);
  EXPECT_NEAR(over_floor.at(50, 40), 2.0f, 1e-5);
  // A pixel off axis: Z-depth, not range, is what the depth camera reports.
  EXPECT_NEAR(over_floor.at(90, 40), 2.0f, 1e-5);
  // The box edge: x = 1.2 m at 1.5 m depth projects to u = 50 + 100 * 0.2 / 1.5 = 63.3.
  EXPECT_NEAR(over_box.at(62, 40), 1.5f, 1e-5);
  EXPECT_TRUE(std::isnan(over_box.at(64, 40)) || std::abs(over_box.at(64, 40) - 2.0f) < 1e-5);
}

TEST(SimTruth, HeightMapOfABoxIsItsHeightInsideAndZeroOutside) {
  const Scene scene = one_box_scene();
  auto traced = TracedScene::build(scene, 0);
  ASSERT_TRUE(traced.ok());
  auto grid = grid_from_extent(0.0, -1.0, 2.0, 2.0, 0.05);
  ASSERT_TRUE(grid.ok());
  const HeightMap heights = truth_height_map(*traced, *grid, 3);
  for (std::uint32_t j = 0; j < grid->height; ++j) {
    for (std::uint32_t i = 0; i < grid->width; ++i) {
      const double x0 = grid->x0 + i * 0.05, y0 = grid->y0 + j * 0.05;
      const bool inside = x0 >= 0.8 - 1e-9 && x0 + 0.05 <= 1.2 + 1e-9 && y0 >= -0.3 - 1e-9 &&
                          y0 + 0.05 <= 0.3 + 1e-9;
      const bool outside = x0 + 0.05 <= 0.8 + 1e-9 || x0 >= 1.2 - 1e-9 ||
                           y0 + 0.05 <= -0.3 + 1e-9 || y0 >= 0.3 - 1e-9;
      if (inside) {
        EXPECT_NEAR(heights.at(i, j), 0.5f, 1e-5) << i << "," << j;
      }
      if (outside) {
        EXPECT_EQ(heights.at(i, j), 0.0f) << i << "," << j;
      }
    }
  }
  const FloorTruth floor = truth_floor(*traced, *grid, 3);
  EXPECT_EQ(floor.solid[grid->index(20, 20)], 1);  // (1.025, 0.025): on the box
  EXPECT_EQ(floor.solid[grid->index(5, 20)], 0);
  EXPECT_EQ(floor.patch[grid->index(20, 20)], 0);
}

TEST(SimTruth, PatchesAreAFewMillimetresAndInTheirOwnLayer) {
  auto scene = load_scene("lab");
  ASSERT_TRUE(scene.ok());
  auto traced = TracedScene::build(*scene, 0);
  ASSERT_TRUE(traced.ok());
  auto grid = grid_from_extent(-2, -2, 4, 4, 0.02);
  ASSERT_TRUE(grid.ok());
  const FloorTruth floor = truth_floor(*traced, *grid, 2);
  const HeightMap heights = truth_height_map(*traced, *grid, 2);
  // red_patch at (-0.55, 0.25): covered, flat (3 mm), and not solid.
  const auto i = static_cast<std::uint32_t>((-0.55 + 2) / 0.02),
             j = static_cast<std::uint32_t>((0.25 + 2) / 0.02);
  EXPECT_EQ(floor.patch[grid->index(i, j)], 1);
  EXPECT_EQ(floor.solid[grid->index(i, j)], 0);
  EXPECT_NEAR(heights.at(i, j), 0.003f, 1e-5);
  // The 8 cm step.
  const auto si = static_cast<std::uint32_t>((1.6 + 2) / 0.02),
             sj = static_cast<std::uint32_t>((0.0 + 2) / 0.02);
  EXPECT_NEAR(heights.at(si, sj), 0.08f, 1e-5);
  std::size_t patch_cells = 0;
  for (auto c : floor.patch) patch_cells += c;
  // Four patches: 0.24 + 0.2025 + 0.24 + 0.0875 m^2 = 0.77 m^2, 1925 cells of 4 cm^2 (+ edges).
  EXPECT_GT(patch_cells, 1850u);
  EXPECT_LT(patch_cells, 2100u);
}

TEST(SimSensors, ToFStatisticsMatchTheirSettings) {
  // A wall (a big box face) 2 m in front of the sensor, facing it.
  auto scene = parse_scene(
      "floor: {tile: 0}\nobjects:\n  - {name: wall, type: box, size: [0.2, 6, 4], pose: [2.1, 0, "
      "0], reflectivity: 0.8}\n",
      "wall");
  ASSERT_TRUE(scene.ok()) << scene.message();
  auto traced = TracedScene::build(*scene, 0);
  ASSERT_TRUE(traced.ok());
  const CameraModel tof = swissranger_sr2();
  const CameraRays rays = make_camera_rays(tof, 2);
  // Camera at (0, 0, 1.5) looking along +x (optical z = world x, image x = world -y).
  Pose T = Pose::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1.5);
  TofOptions options;
  const TofFrame frame = render_tof(*traced, rays, T, options);
  double sum = 0, sum2 = 0, offset_max = 0, offset_sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < frame.range.metres.size(); ++i) {
    offset_max = std::max(offset_max, static_cast<double>(std::abs(frame.offsets[i])));
    offset_sum += frame.offsets[i];
    if (!std::isfinite(frame.range.metres[i]) || frame.mixed[i]) continue;
    const double residual =
        (frame.range.metres[i] - frame.offsets[i] - frame.true_range.metres[i]) /
        frame.true_range.metres[i];
    sum += residual;
    sum2 += residual * residual;
    ++n;
  }
  ASSERT_GT(n, 15000u);
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  std::printf("ToF on a wall: relative noise %.5f (set 0.004), offsets within %.4f m (mean %.5f)\n",
              sigma, offset_max, offset_sum / frame.offsets.size());
  EXPECT_NEAR(sigma, 0.004, 0.0004);
  EXPECT_NEAR(mean, 0.0, 0.0002);
  EXPECT_LE(offset_max, 0.0201);
  EXPECT_GT(offset_max, 0.012);
  EXPECT_NEAR(offset_sum / frame.offsets.size(), 0.0, 0.002);
  // The centre pixel sees the wall face at 2.0 m.
  EXPECT_NEAR(frame.true_range.at(80, 62), 2.0f, 0.01f);
}

TEST(SimSensors, ToFMixedPixelsAtDepthEdgesAndPhaseWrap) {
  // A thin post 1.5 m away in front of a wall 9 m away: the post's outline mixes both ranges,
  // and the wall is beyond the 7.5 m ambiguity range, so it wraps to about 1.5 m.
  auto scene = parse_scene(
      "floor: {tile: 0}\nobjects:\n  - {name: post, type: box, size: [0.1, 0.3, 4], pose: [1.55, "
      "0.013, 0]}\n"
      "  - {name: wall, type: box, size: [0.2, 30, 6], pose: [9.1, 0, 0], reflectivity: 1.0}\n",
      "post");
  ASSERT_TRUE(scene.ok()) << scene.message();
  auto traced = TracedScene::build(*scene, 0);
  ASSERT_TRUE(traced.ok());
  const CameraRays rays = make_camera_rays(swissranger_sr2(), 2);
  Pose T = Pose::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3d(0, 0, 1.5);
  TofOptions options;
  options.min_amplitude = 1;  // keep the far wall valid
  const TofFrame frame = render_tof(*traced, rays, T, options);
  std::size_t mixed = 0, between = 0;
  for (std::size_t i = 0; i < frame.mixed.size(); ++i) {
    if (!frame.mixed[i]) continue;
    ++mixed;
    const float r = frame.range.metres[i] - frame.offsets[i];
    if (std::isfinite(r)) ++between;
  }
  EXPECT_GT(mixed, 100u);  // the post's two vertical edges, 124 rows each
  EXPECT_LT(mixed, 600u);
  EXPECT_GT(between, 0u);
  // Row 62, column 20: the wall, at 9 m straight ahead plus the angle: wrapped by 7.5 m.
  const float wall_true = frame.true_range.at(20, 62);
  EXPECT_GT(wall_true, 9.0f);
  EXPECT_NEAR(frame.range.at(20, 62) - frame.offsets[62 * 160 + 20], wall_true - 7.5f, 0.2f);
}

TEST(SimSensors, DeterministicForASeed) {
  auto scene = load_scene("lab");
  ASSERT_TRUE(scene.ok());
  auto traced = TracedScene::build(*scene, 0);
  ASSERT_TRUE(traced.ok());
  CameraModel camera = pinhole(320, 240, 260);
  camera.distortion.k1 = -0.2;
  const CameraRays rays = make_camera_rays(camera, 1);
  Pose T = Pose::Identity();
  T.linear() =
      Eigen::AngleAxisd(-std::numbers::pi / 2 - 0.6, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.linear() =
      Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      T.linear();
  T.translation() = Eigen::Vector3d(-1.5, 0, 1.4);
  ColourOptions options;
  options.seed = 9;
  const ImageRGB8 a = render_colour(*traced, rays, T, options);
  const ImageRGB8 b = render_colour(*traced, rays, T, options);
  EXPECT_EQ(a.pixels, b.pixels);
  options.seed = 10;
  const ImageRGB8 c = render_colour(*traced, rays, T, options);
  EXPECT_NE(a.pixels, c.pixels);
  DepthOptions depth;
  const DepthImage z = render_z_depth(*traced, rays, T, depth);
  std::size_t holes = 0, valid = 0;
  for (float d : z.metres) {
    if (!std::isfinite(d)) {
      ++holes;
      continue;
    }
    ++valid;
    EXPECT_NEAR(d * 1000, std::round(d * 1000), 1e-3);  // quantized to 1 mm counts
  }
  EXPECT_GT(valid, 50000u);
  EXPECT_GT(holes, 10u);  // at the boxes' outlines
}

TEST(SimScene, MovingObjectsFollowTheirPaths) {
  auto scene = load_scene("lab-dynamic");
  ASSERT_TRUE(scene.ok());
  auto grid = grid_from_extent(-2, -2, 4, 4, 0.05);
  ASSERT_TRUE(grid.ok());
  auto at0 = TracedScene::build(*scene, 0.0);
  auto at10 = TracedScene::build(*scene, 10.0);
  ASSERT_TRUE(at0.ok() && at10.ok());
  const HeightMap h0 = truth_height_map(*at0, *grid, 1);
  const HeightMap h10 = truth_height_map(*at10, *grid, 1);
  // crossing_box: (0.9, 1.6) at t = 0, (0.9, -0.2) at t = 10, 0.30 m tall.
  auto cell = [&](double x, double y) {
    return std::pair{static_cast<std::uint32_t>((x + 2) / 0.05),
                     static_cast<std::uint32_t>((y + 2) / 0.05)};
  };
  const auto [i0, j0] = cell(0.9, 1.6);
  const auto [i1, j1] = cell(0.9, -0.2);
  EXPECT_NEAR(h0.at(i0, j0), 0.30f, 1e-5);
  EXPECT_EQ(h0.at(i1, j1), 0.0f);
  EXPECT_NEAR(h10.at(i1, j1), 0.30f, 1e-5);
  EXPECT_EQ(h10.at(i0, j0), 0.0f);
  const Keyframe goal = path_at(scene->goal_path, 6.0);
  EXPECT_NEAR(goal.y, 0.4, 1e-12);
}

}  // namespace
}  // namespace stepmap

namespace stepmap {
namespace {

TEST(SimScene, ObjectsAndTheGoalMoveAtRunTime) {
  auto scene = sim::load_scene("lab");
  ASSERT_TRUE(scene.ok());
  // The experimenter slides box_a onto the robot's path at t = 5 s, over 2 s.
  ASSERT_TRUE(sim::move_object(*scene, "box_a", 5.0, 0.0, 0.0, 0.0, 2.0).ok());
  const sim::SceneObject* box = nullptr;
  for (const auto& o : scene->objects) {
    if (o.name == "box_a") box = &o;
  }
  ASSERT_NE(box, nullptr);
  EXPECT_NEAR(sim::object_pose_at(*box, 4.0).y, 1.30, 1e-12);  // unchanged before
  EXPECT_NEAR(sim::object_pose_at(*box, 6.0).y, 0.65, 1e-12);  // halfway
  EXPECT_NEAR(sim::object_pose_at(*box, 9.0).y, 0.0, 1e-12);   // arrived
  auto at8 = sim::TracedScene::build(*scene, 8.0);
  ASSERT_TRUE(at8.ok());
  auto grid = grid_from_extent(-0.1, -0.1, 0.2, 0.2, 0.05);
  ASSERT_TRUE(grid.ok());
  EXPECT_NEAR(sim::truth_height_map(*at8, *grid, 1).at(2, 2), 0.25f, 1e-5);
  ASSERT_TRUE(sim::move_goal(*scene, 3.0, 1.0, 1.0, 0.5, 0.0).ok());
  EXPECT_NEAR(sim::path_at(scene->goal_path, 3.5).x, 1.0, 1e-9);
  EXPECT_NEAR(sim::path_at(scene->goal_path, 2.0).x, 1.6, 1e-9);
  EXPECT_FALSE(sim::move_object(*scene, "no_such", 1, 0, 0, 0).ok());
  EXPECT_FALSE(sim::move_object(*scene, "box_a", 1, std::nan(""), 0, 0).ok());
}

TEST(SimScene, ToFWallAtAKnownDistance) {
  const sim::Scene wall = sim::tof_wall_scene(1.5);
  auto traced = sim::TracedScene::build(wall, 0);
  ASSERT_TRUE(traced.ok());
  const std::vector<sim::Ray> ray{{Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(1, 0, 0), 1e30f}};
  std::vector<sim::Hit> hit(1);
  traced->trace(ray, hit);
  EXPECT_EQ(hit[0].object, 0);
  EXPECT_NEAR(hit[0].t, 1.5f, 1e-6);
}

}  // namespace
}  // namespace stepmap

namespace stepmap {
namespace {

TEST(SimTruth, SeenCellsAreTheCameraFootprintMinusOcclusion) {
  // Looking straight down from 2 m with a 100 x 80 px, f = 100 camera: the floor footprint is
  // 2.0 x 1.6 m around (-1, 0); the box at (1, 0) is outside it. From above the box, its top
  // hides the floor under it.
  const auto scene = sim::parse_scene(
      "floor: {tile: 0}\nobjects:\n  - {name: box, type: box, size: [0.4, 0.6, 0.5], pose: [1.0, "
      "0.0, 0]}\n",
      "b");
  ASSERT_TRUE(scene.ok());
  auto traced = sim::TracedScene::build(*scene, 0);
  ASSERT_TRUE(traced.ok());
  CameraModel camera;
  camera.width = 100;
  camera.height = 80;
  camera.fx = camera.fy = 100;
  camera.cx = 49.5;
  camera.cy = 39.5;
  const sim::CameraRays rays = sim::make_camera_rays(camera, 2);
  Pose down = Pose::Identity();
  down.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  down.translation() = Eigen::Vector3d(-1, 0, 2);
  auto grid = grid_from_extent(-3, -2, 6, 4, 0.1);
  ASSERT_TRUE(grid.ok());
  const auto seen = sim::seen_floor_cells(*traced, rays, down, *grid);
  std::size_t count = 0;
  for (auto c : seen) count += c;
  EXPECT_EQ(count, 20u * 16u);              // exactly the 2.0 x 1.6 m footprint at 0.1 m cells
  EXPECT_EQ(seen[grid->index(20, 20)], 1);  // (-0.95, 0.05)
  EXPECT_EQ(seen[grid->index(40, 20)], 0);  // under the box, outside the view
  down.translation() = Eigen::Vector3d(1, 0, 2);
  const auto over_box = sim::seen_floor_cells(*traced, rays, down, *grid);
  EXPECT_EQ(over_box[grid->index(40, 20)], 0);  // (1.05, 0.05): under the box top
  EXPECT_EQ(over_box[grid->index(40, 13)], 1);  // (1.05, -0.65): beside it, in view
}

}  // namespace
}  // namespace stepmap
