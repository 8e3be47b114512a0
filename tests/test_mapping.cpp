// The map builder (mapping/map_builder.h): both backends keep a frame whole or leave every map
// bit-identical, and they agree with each other on a synthetic scene whose truth is known: a
// camera and a Z-depth sensor above a grey floor with a red square and a 10 cm platform.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <thread>

#include "stepmap/core/robot_model.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/planner/planner.h"
#include "stepmap/runtime/live_objects.h"
#include "vulkan_fixture.h"

namespace stepmap {
namespace {

constexpr double kPlatform = 0.10;  // the platform's top [m]

CameraModel test_camera() {
  CameraModel c;
  c.width = 160;
  c.height = 120;
  c.fx = c.fy = 120;
  c.cx = 79.5;
  c.cy = 59.5;
  return c;
}

bool in_square(double x, double y) {  // the red square on the floor
  return x > 0.55 && x < 0.75 && y > -0.15 && y < 0.05;
}
bool on_platform(double x, double y) {
  return x > 0.85 && x < 1.05 && y > 0.05 && y < 0.25;
}

// The floor (z = 0, or the platform's top) where pixel (u, v) of `camera` at `T` looks, as the
// ray's parameter along the unit-z ray (the Z-depth), or NaN where it does not reach the floor.
double floor_depth(const CameraModel& c, const Pose& T, double u, double v, Eigen::Vector3d& hit) {
  const Eigen::Vector3d d = T.linear() * Eigen::Vector3d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1);
  const Eigen::Vector3d eye = T.translation();
  if (d.z() >= -1e-6) return std::numeric_limits<double>::quiet_NaN();
  double t = -eye.z() / d.z();
  hit = eye + t * d;
  if (on_platform(hit.x(), hit.y())) {
    t = (kPlatform - eye.z()) / d.z();
    hit = eye + t * d;
  }
  return t;
}

struct Scene {
  CameraModel camera = test_camera();
  Pose T_world_camera;
  ImageRGB8 image;
  std::vector<float> depth;
};

Scene make_scene() {
  Scene s;
  s.T_world_camera = *look_at(Eigen::Vector3d(0.1, 0.0, 1.0), Eigen::Vector3d(0.8, 0.05, 0.0));
  s.image = ImageRGB8(s.camera.width, s.camera.height);
  s.depth.assign(std::size_t{s.camera.width} * s.camera.height, 0.0f);
  for (std::uint32_t v = 0; v < s.camera.height; ++v) {
    for (std::uint32_t u = 0; u < s.camera.width; ++u) {
      Eigen::Vector3d hit;
      const double z = floor_depth(s.camera, s.T_world_camera, u, v, hit);
      std::uint8_t* px = s.image.at(u, v);
      const bool red = std::isfinite(z) && in_square(hit.x(), hit.y());
      px[0] = red ? 200 : 128;
      px[1] = red ? 30 : 128;
      px[2] = red ? 30 : 128;
      s.depth[std::size_t{v} * s.camera.width + u] = std::isfinite(z) ? static_cast<float>(z) : 0;
    }
  }
  return s;
}

mapping::MapSettings test_settings() {
  mapping::MapSettings m;
  m.grid = *grid_from_extent(0.2, -0.6, 1.2, 1.2, 0.02);
  ColourClass red;
  red.name = "red";
  red.lo = {60, 90, 190};
  red.hi = {110, 140, 255};
  m.classes = {red};
  m.cameras = {mapping::CameraSensor{test_camera()}};
  mapping::RangeSensor range;
  range.camera = test_camera();
  range.filters.steep_cos = std::cos(70.0 * M_PI / 180.0);
  m.ranges = {range};
  return m;
}

const mapping::MapRequest kAll{true, true, true, true, true, false};

// Every map's bytes, in one comparable value.
std::vector<std::uint8_t> snapshot(const mapping::MapOutputs& o) {
  std::vector<std::uint8_t> bytes;
  auto add = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
  };
  add(o.occupancy.cells.data(), o.occupancy.cells.size());
  add(o.obstacle_words.data(), o.obstacle_words.size() * 4);
  add(o.segments.data(), o.segments.size() * 4);
  add(o.heights.height.data(), o.heights.height.size() * 4);
  add(o.mosaic.rgba.data(), o.mosaic.rgba.size() * 4);
  add(o.mosaic.last_seen.data(), o.mosaic.last_seen.size() * 4);
  return bytes;
}

class Mapping : public test::VulkanTest {
 protected:
  std::unique_ptr<mapping::MapBuilder> make(const std::string& backend) {
    auto b = backend == "vulkan" ? mapping::create_vulkan_map_builder(ctx(), test_settings())
                                 : mapping::create_map_builder(backend, test_settings());
    EXPECT_TRUE(b) << b.message();
    return b ? std::move(*b) : nullptr;
  }

  // A good frame, then one whose image is fine but whose range frame has a NaN pose: the camera
  // path's kernels are recorded before the depth path refuses, and none of them may run.
  void frame_is_whole_or_nothing(const std::string& backend) {
    const Scene s = make_scene();
    auto maps = make(backend);
    ASSERT_TRUE(maps);
    const mapping::CameraInput image{0, s.image, s.T_world_camera};
    const mapping::RangeInput range{0, s.depth, s.T_world_camera};
    mapping::MapFrame frame;
    frame.index = 1;
    frame.images = {&image, 1};
    frame.ranges = {&range, 1};
    ASSERT_TRUE(maps->update(frame, kAll));
    const auto before = snapshot(maps->outputs());

    Scene moved = make_scene();
    moved.T_world_camera.translation().x() += 0.2;
    const mapping::CameraInput image2{0, moved.image, moved.T_world_camera};
    Pose bad = s.T_world_camera;
    bad.translation().y() = std::numeric_limits<double>::quiet_NaN();
    const mapping::RangeInput range2{0, s.depth, bad};
    frame.index = 2;
    frame.images = {&image2, 1};
    frame.ranges = {&range2, 1};
    const Status refused = maps->update(frame, kAll);
    EXPECT_FALSE(refused);
    ASSERT_TRUE(maps->fetch(kAll));
    EXPECT_TRUE(snapshot(maps->outputs()) == before)
        << backend << ": a refused frame changed a map";

    // Shapes are refused by name before any kernel.
    const std::vector<float> short_depth(10, 1.0f);
    const mapping::RangeInput range3{0, short_depth, s.T_world_camera};
    frame.ranges = {&range3, 1};
    const Status wrong = maps->update(frame, kAll);
    ASSERT_FALSE(wrong);
    EXPECT_NE(wrong.message().find("range sensor 0"), std::string::npos) << wrong.message();
    const mapping::RangeInput range4{3, s.depth, s.T_world_camera};
    frame.ranges = {&range4, 1};
    EXPECT_FALSE(maps->update(frame, kAll));
    ASSERT_TRUE(maps->fetch(kAll));
    EXPECT_TRUE(snapshot(maps->outputs()) == before);
  }
};

TEST_F(Mapping, VulkanFrameIsWholeOrNothing) {
  frame_is_whole_or_nothing("vulkan");
}

TEST_F(Mapping, ReferenceFrameIsWholeOrNothing) {
  frame_is_whole_or_nothing("reference");
}

// Both backends against the scene's truth and each other: the square is an obstacle, the floor
// free, the platform 10 cm high, the floor 0.
TEST_F(Mapping, BackendsAgreeWithTheTruth) {
  const Scene s = make_scene();
  auto gpu = make("vulkan");
  auto cpu = make("reference");
  ASSERT_TRUE(gpu && cpu);
  const mapping::CameraInput image{0, s.image, s.T_world_camera};
  const mapping::RangeInput range{0, s.depth, s.T_world_camera};
  mapping::MapFrame frame;
  frame.images = {&image, 1};
  frame.ranges = {&range, 1};
  ASSERT_TRUE(gpu->update(frame, kAll));
  ASSERT_TRUE(cpu->update(frame, kAll));
  const mapping::MapOutputs& a = gpu->outputs();
  const mapping::MapOutputs& b = cpu->outputs();
  const GridSpec& g = test_settings().grid;
  const auto mask_a = mapping::obstacle_cells(a.obstacle_words, g);
  const auto mask_b = mapping::obstacle_cells(b.obstacle_words, g);
  std::size_t cells = 0, mask_same = 0, occupancy_same = 0, truth_cells = 0, square_cells = 0,
              truth_same = 0, heights_both = 0, heights_close = 0;
  std::size_t platform = 0, platform_right = 0;
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const std::size_t c = g.index(i, j);
      if (a.mosaic.last_seen[c] == kNeverSeen) continue;
      ++cells;
      mask_same += mask_a[c] == mask_b[c];
      occupancy_same += a.occupancy.cells[c] == b.occupancy.cells[c];
      const double x = g.cell_centre_x(i), y = g.cell_centre_y(j);
      // The truth away from the square's edges, where a cell is all square or all floor.
      const double e = g.resolution;
      const bool inside = in_square(x - e, y - e) && in_square(x + e, y + e);
      const bool outside = !in_square(x - e, y - e) && !in_square(x + e, y + e) &&
                           !in_square(x - e, y + e) && !in_square(x + e, y - e);
      if (!on_platform(x, y) && (inside || outside)) {
        ++truth_cells;
        square_cells += inside;
        truth_same += (mask_a[c] != 0) == inside;
      }
      const float ha = a.heights.height[c], hb = b.heights.height[c];
      if (std::isfinite(ha) && std::isfinite(hb)) {
        ++heights_both;
        heights_close += std::abs(ha - hb) < 1e-3f;
        const bool inner = on_platform(x - 0.03, y - 0.03) && on_platform(x + 0.03, y + 0.03);
        if (inner) {
          ++platform;
          platform_right += std::abs(ha - kPlatform) < 5e-3;
        }
      }
    }
  }
  ASSERT_GT(cells, 1000u);
  EXPECT_GE(mask_same, cells * 999 / 1000);
  EXPECT_GT(truth_cells, cells * 9 / 10);
  EXPECT_GT(square_cells, 40u);
  EXPECT_GE(truth_same, truth_cells * 995 / 1000);
  EXPECT_GE(heights_close, heights_both * 99 / 100);
  EXPECT_GT(platform, 20u);
  EXPECT_EQ(platform_right, platform);
  EXPECT_GE(occupancy_same, cells * 999 / 1000);
}

// Before any image the camera's maps say nothing is known, on both backends (the device's
// layers are cleared when the builder is made, not left as the allocation found them).
TEST_F(Mapping, MapsBeforeAnyFrameAreUnknown) {
  for (const std::string backend : {"vulkan", "reference"}) {
    auto maps = make(backend);
    ASSERT_TRUE(maps);
    ASSERT_TRUE(maps->fetch(kAll));
    const mapping::MapOutputs& o = maps->outputs();
    EXPECT_EQ(o.occupancy.cells, std::vector<std::int8_t>(o.occupancy.cells.size(), kOccUnknown))
        << backend;
    EXPECT_EQ(o.segments, std::vector<std::uint32_t>(o.segments.size(), 0u)) << backend;
    for (const std::uint32_t w : o.obstacle_words) ASSERT_EQ(w, 0u) << backend;
    for (const float h : o.heights.height) ASSERT_TRUE(std::isnan(h)) << backend;
  }
}

// A first frame refused after the camera path recorded its one-time uploads (on a device that
// stages them, so the copies really are lost with the frame): the next frame gives the maps a
// fresh builder gives, so the kernels' "uploaded" flags were undone.
TEST_F(Mapping, RefusedFirstFrameUndoesOneTimeUploads) {
  mapping::MapSettings settings = test_settings();
  settings.occupancy_grid = *grid_from_extent(0.2, -0.6, 1.2, 1.2, 0.05);  // needs the cover
  auto refused = mapping::create_vulkan_map_builder(staged_ctx(), settings);
  auto fresh = mapping::create_vulkan_map_builder(staged_ctx(), settings);
  ASSERT_TRUE(refused && fresh);
  const Scene s = make_scene();
  const mapping::CameraInput image{0, s.image, s.T_world_camera};
  Pose bad = s.T_world_camera;
  bad.translation().z() = std::numeric_limits<double>::quiet_NaN();
  const mapping::RangeInput bad_range{0, s.depth, bad};
  mapping::MapFrame frame;
  frame.index = 1;
  frame.images = {&image, 1};
  frame.ranges = {&bad_range, 1};
  ASSERT_FALSE((*refused)->update(frame, kAll));
  const mapping::RangeInput range{0, s.depth, s.T_world_camera};
  frame.ranges = {&range, 1};
  ASSERT_TRUE((*refused)->update(frame, kAll));
  ASSERT_TRUE((*fresh)->update(frame, kAll));
  EXPECT_TRUE(snapshot((*refused)->outputs()) == snapshot((*fresh)->outputs()));
  std::size_t occupied = 0;
  for (const std::int8_t c : (*fresh)->outputs().occupancy.cells) occupied += c == kOccOccupied;
  EXPECT_GT(occupied, 0u);
}

// What a frame may not hold, refused by name on both backends, the maps untouched.
TEST_F(Mapping, FramesThatBreakTheRulesAreRefused) {
  const Scene s = make_scene();
  for (const std::string backend : {"vulkan", "reference"}) {
    auto maps = make(backend);
    ASSERT_TRUE(maps);
    ASSERT_TRUE(maps->fetch(kAll));
    const auto before = snapshot(maps->outputs());
    const mapping::CameraInput twice[2] = {{0, s.image, s.T_world_camera},
                                           {0, s.image, s.T_world_camera}};
    mapping::MapFrame frame;
    frame.images = {twice, 2};
    Status r = maps->update(frame, kAll);
    ASSERT_FALSE(r);
    EXPECT_NE(r.message().find("two images of camera 0"), std::string::npos) << r.message();
    const std::vector<BodyBox> body(mapping::kMaxBodyBoxes + 1);
    frame.images = {twice, 1};
    frame.body = body;
    EXPECT_FALSE(maps->update(frame, kAll));
    frame.body = {};
    frame.index = kNeverSeen;
    EXPECT_FALSE(maps->update(frame, kAll));
    ASSERT_TRUE(maps->fetch(kAll));
    EXPECT_TRUE(snapshot(maps->outputs()) == before) << backend;
  }
}

// Points come back for the sensors of the frame that asked, and only for them.
TEST_F(Mapping, PointsAreThisFramesOnly) {
  const Scene s = make_scene();
  for (const std::string backend : {"vulkan", "reference"}) {
    auto maps = make(backend);
    ASSERT_TRUE(maps);
    const mapping::CameraInput image{0, s.image, s.T_world_camera};
    const mapping::RangeInput range{0, s.depth, s.T_world_camera};
    mapping::MapFrame frame;
    frame.images = {&image, 1};
    frame.ranges = {&range, 1};
    mapping::MapRequest want;
    want.points = true;
    ASSERT_TRUE(maps->update(frame, want));
    ASSERT_EQ(maps->outputs().points.size(), 1u);
    const auto& points = maps->outputs().points[0];
    ASSERT_EQ(points.size(), s.depth.size());
    std::size_t valid = 0;
    for (const auto& p : points) {
      if (p[3] == 0) continue;
      ++valid;
      // The scene's surfaces: the floor and the platform's top.
      EXPECT_TRUE(std::abs(p[2]) < 1e-3 || std::abs(p[2] - kPlatform) < 1e-3) << p[2];
    }
    EXPECT_GT(valid, s.depth.size() / 2) << backend;
    frame.index = 1;
    frame.ranges = {};
    ASSERT_TRUE(maps->update(frame, want));
    EXPECT_TRUE(maps->outputs().points[0].empty()) << backend;
  }
}

// docs/API.md, Threads: a planner's plan and a builder's update run on two threads at once, and
// each gives what it gives alone. The builder owns its context, as create_map_builder makes it.
TEST_F(Mapping, PlanAndUpdateRunOnTwoThreadsAtOnce) {
  const Scene s = make_scene();
  auto frames = [&](mapping::MapBuilder& maps) {
    for (std::uint32_t k = 1; k <= 12; ++k) {
      Pose T = s.T_world_camera;
      T.translation().x() += 0.01 * k;
      const mapping::CameraInput image{0, s.image, T};
      const mapping::RangeInput range{0, s.depth, T};
      mapping::MapFrame frame;
      frame.index = k;
      frame.images = {&image, 1};
      frame.ranges = {&range, 1};
      ASSERT_TRUE(maps.update(frame, kAll));
    }
  };
  mapping::MapSettings settings = test_settings();
  settings.validate = true;
  auto alone = mapping::create_owned_vulkan_map_builder(settings);
  auto shared = mapping::create_owned_vulkan_map_builder(settings);
  ASSERT_TRUE(alone && shared) << (alone ? shared.message() : alone.message());
  frames(**alone);

  auto robot = load_robot("hrp2");
  ASSERT_TRUE(robot) << robot.message();
  OccupancyGrid room = OccupancyGrid::filled(*grid_from_extent(0, 0, 2, 1.2, 0.02), 0);
  for (std::uint32_t j = 0; j < 40; ++j) room.at(50, j) = 100;  // a wall with a way round
  auto terrain = planner::Terrain::create(room, std::nullopt);
  ASSERT_TRUE(terrain) << terrain.message();
  planner::PlannerOptions options;
  options.epsilon = 2.0;
  auto planner = planner::FootstepPlanner::create(*robot, std::move(*terrain), options);
  ASSERT_TRUE(planner) << planner.message();
  const double w = robot->stance_width;
  ASSERT_TRUE(planner->set_goal(planner::stance_at(1.7, 0.4, 0, planner::Foot::Left, w)));
  const planner::Stance start = planner::stance_at(0.3, 0.4, 0, planner::Foot::Left, w);
  const planner::PlanResult first = planner->plan(start);
  ASSERT_EQ(first.status, planner::PlanStatus::Found);

  std::vector<planner::PlanResult> plans;
  std::thread planning([&] {
    for (int i = 0; i < 6; ++i) plans.push_back(planner->plan(start));
  });
  frames(**shared);
  planning.join();
  EXPECT_TRUE(snapshot((*shared)->outputs()) == snapshot((*alone)->outputs()));
  EXPECT_EQ((*shared)->validation_errors() + (*alone)->validation_errors(), 0u);
  for (const planner::PlanResult& p : plans) {
    ASSERT_EQ(p.steps.size(), first.steps.size());
    EXPECT_EQ(p.cost, first.cost);
    EXPECT_EQ(p.expansions, first.expansions);
  }
}

// runtime/live_objects.h: a builder's Vulkan objects are counted while it lives and all gone with
// it; after its first frame (which makes what the builder makes lazily) frames create none, the
// soak run's premise.
TEST_F(Mapping, VulkanObjectsAreCountedAndAllGoWithTheBuilder) {
  const vk::LiveVulkanObjects before = vk::live_vulkan_objects();
  const Scene s = make_scene();
  {
    auto maps = mapping::create_owned_vulkan_map_builder(test_settings());
    ASSERT_TRUE(maps) << maps.message();
    const vk::LiveVulkanObjects built = vk::live_vulkan_objects();
    EXPECT_EQ(built.devices, before.devices + 1);
    EXPECT_EQ(built.instances, before.instances + 1);
    EXPECT_GT(built.device_objects, before.device_objects + 20);
    const mapping::CameraInput image{0, s.image, s.T_world_camera};
    const mapping::RangeInput range{0, s.depth, s.T_world_camera};
    mapping::MapFrame frame;
    frame.images = {&image, 1};
    frame.ranges = {&range, 1};
    frame.index = 1;
    ASSERT_TRUE((*maps)->update(frame, kAll));
    const vk::LiveVulkanObjects warm = vk::live_vulkan_objects();
    for (std::uint32_t k = 2; k <= 6; ++k) {
      frame.index = k;
      ASSERT_TRUE((*maps)->update(frame, kAll));
    }
    const vk::LiveVulkanObjects mapped = vk::live_vulkan_objects();
    EXPECT_EQ(mapped.device_objects, warm.device_objects) << "frames made Vulkan objects";
  }
  const vk::LiveVulkanObjects after = vk::live_vulkan_objects();
  EXPECT_EQ(after.device_objects, before.device_objects);
  EXPECT_EQ(after.devices, before.devices);
  EXPECT_EQ(after.instances, before.instances);
}

TEST(MappingSettings, AreCheckedByName) {
  mapping::MapSettings s = test_settings();
  s.classes.clear();
  auto b = mapping::create_map_builder("reference", s);
  ASSERT_FALSE(b);
  EXPECT_NE(b.message().find("colour classes"), std::string::npos) << b.message();
  s = test_settings();
  s.ranges[0].far = s.ranges[0].near;
  b = mapping::create_map_builder("reference", s);
  ASSERT_FALSE(b);
  EXPECT_NE(b.message().find("range sensor 0"), std::string::npos) << b.message();
  s = test_settings();
  s.median_radius = 3;
  EXPECT_FALSE(mapping::create_map_builder("reference", s));
  s = test_settings();
  s.open_x = 64;
  EXPECT_FALSE(mapping::create_map_builder("reference", s));
  s = test_settings();
  s.ranges[0].filters.steep_cos = 1.0f;
  EXPECT_FALSE(mapping::create_map_builder("reference", s));
  s = test_settings();
  s.cameras[0].camera.fx = 0;
  b = mapping::create_map_builder("reference", s);
  ASSERT_FALSE(b);
  EXPECT_NE(b.message().find("camera 0"), std::string::npos) << b.message();
  s = test_settings();
  s.median_radius = 0;  // the default median_min_known is then ignored
  EXPECT_TRUE(mapping::create_map_builder("reference", s)) << "median 0 with min_known 5";
  EXPECT_FALSE(mapping::create_map_builder("cuda", test_settings()));
}

}  // namespace
}  // namespace stepmap
