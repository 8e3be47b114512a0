// The online mapper (mapping/online_mapper.h): frames as drivers give them, refused when they
// break the ordering rule or are malformed with nothing changed, and applied in timestamp order
// with the same maps as the MapBuilder fed the same frames by hand. On the reference backend,
// which needs no device; the builder's own tests cover the backends' agreement.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "stepmap/mapping/online_mapper.h"

namespace stepmap {
namespace {

using mapping::SensorId;
using mapping::SensorKind;

CameraModel small_camera() {
  CameraModel c;
  c.width = 40;
  c.height = 30;
  c.fx = c.fy = 30;
  c.cx = 19.5;
  c.cy = 14.5;
  return c;
}

mapping::MapSettings settings() {
  mapping::MapSettings m;
  m.grid = *grid_from_extent(-1, -1, 2, 2, 0.05);
  ColourClass red;
  red.name = "red";
  red.lo = {60, 90, 190};
  red.hi = {110, 140, 255};
  m.classes = {red};
  m.cameras = {mapping::CameraSensor{small_camera()}};
  mapping::RangeSensor range;
  range.camera = small_camera();
  m.ranges = {range, range};
  return m;
}

std::unique_ptr<mapping::MapBuilder> builder() {
  auto b = mapping::create_map_builder("reference", settings());
  EXPECT_TRUE(b) << b.message();
  return std::move(*b);
}

// A sensor 1 m above the floor at x, looking straight down.
Pose above(double x) {
  return *look_at(Eigen::Vector3d(x, 0, 1), Eigen::Vector3d(x + 1e-3, 0, 0));
}

ImageRGB8 grey() {
  ImageRGB8 image(40, 30);
  for (auto& v : image.pixels) v = 128;
  return image;
}

// A floor 1 m below: Z-depth 1 m everywhere (0.2 m in one corner, a box top at 0.8 m).
std::vector<float> floor_depth() {
  std::vector<float> d(40 * 30, 1.0f);
  for (int v = 0; v < 8; ++v)
    for (int u = 0; u < 8; ++u) d[v * 40 + u] = 0.2f;
  return d;
}

const mapping::MapRequest kAll{true, true, true, true, true, false};

std::vector<float> heights(const mapping::MapOutputs& o) {
  return o.heights.height;
}

bool same_heights(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) != std::isnan(b[i])) return false;
    if (!std::isnan(a[i]) && a[i] != b[i]) return false;
  }
  return true;
}

TEST(OnlineMapper, AppliesFramesInTimestampOrderAsTheBuilderWould) {
  // Two range sensors, added out of time order across sensors (each in order on its own), and
  // two frames of one sensor: the rounds are (r1 t=0.1, r0 t=0.2), then (r0 t=0.3).
  const std::vector<float> depth = floor_depth();
  mapping::OnlineMapper online(builder());
  ASSERT_TRUE(online.add_ranges(0, 0.2, depth, above(0.0)));
  ASSERT_TRUE(online.add_ranges(1, 0.1, depth, above(0.1)));
  ASSERT_TRUE(online.add_ranges(0, 0.3, depth, above(0.2)));
  EXPECT_EQ(online.pending(), 3u);
  ASSERT_TRUE(online.update(kAll));
  EXPECT_EQ(online.pending(), 0u);

  auto by_hand = builder();
  const mapping::RangeInput first[] = {{1, depth, above(0.1)}, {0, depth, above(0.0)}};
  const mapping::RangeInput second[] = {{0, depth, above(0.2)}};
  mapping::MapFrame f;
  f.index = 1;
  f.ranges = first;
  ASSERT_TRUE(by_hand->update(f));
  f.index = 2;
  f.ranges = second;
  ASSERT_TRUE(by_hand->update(f, kAll));
  EXPECT_TRUE(same_heights(heights(online.outputs()), heights(by_hand->outputs())));
  EXPECT_EQ(online.outputs().mosaic.last_seen, by_hand->outputs().mosaic.last_seen);

  // The order matters, so the comparison can fail: the frame at t = 0.3 first, then the rest.
  auto r1_last = builder();
  f.index = 1;
  f.ranges = second;
  ASSERT_TRUE(r1_last->update(f));
  f.index = 2;
  f.ranges = first;
  ASSERT_TRUE(r1_last->update(f, kAll));
  EXPECT_FALSE(same_heights(heights(online.outputs()), heights(r1_last->outputs())));
}

TEST(OnlineMapper, AnOlderFrameIsRefusedAndChangesNothing) {
  const std::vector<float> depth = floor_depth();
  mapping::OnlineMapper online(builder());
  ASSERT_TRUE(online.add_ranges(0, 1.0, depth, above(0)));
  ASSERT_TRUE(online.update(kAll));
  const std::vector<float> before = heights(online.outputs());
  for (double t : {1.0, 0.5, std::numeric_limits<double>::quiet_NaN()}) {
    const Status late = online.add_ranges(0, t, depth, above(0.3));
    ASSERT_FALSE(late) << t;
    EXPECT_NE(late.message().find("range sensor 0"), std::string::npos) << late.message();
  }
  EXPECT_EQ(online.pending(), 0u);
  ASSERT_TRUE(online.update(kAll));
  EXPECT_TRUE(same_heights(heights(online.outputs()), before));
  // Another sensor keeps its own clock.
  EXPECT_TRUE(online.add_ranges(1, 0.5, depth, above(0.3)));
}

TEST(OnlineMapper, BadFramesAreRefusedByNameAndLeaveEverythingAsItWas) {
  const std::vector<float> depth = floor_depth();
  const ImageRGB8 image = grey();
  mapping::OnlineMapper online(builder(), 2);
  ASSERT_TRUE(online.add_image(0, 0.1, image, above(0)));
  ASSERT_TRUE(online.update(kAll));
  const std::vector<float> before = heights(online.outputs());
  const auto mosaic = online.outputs().mosaic.rgba;

  Pose nan_pose = above(0);
  nan_pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  Pose sheared = above(0);
  sheared.linear()(0, 1) += 0.5;
  const ImageRGB8 wrong(20, 30);
  const std::vector<float> short_depth(100, 1.0f);
  const std::vector<std::uint16_t> counts(40 * 30, 1000);
  struct Case {
    Status status;
    const char* names;
  };
  const Case cases[] = {
      {online.add_image(1, 1, image, above(0)), "camera 1"},
      {online.add_image(0, 1, wrong, above(0)), "20x30"},
      {online.add_ranges(0, 1, short_depth, above(0)), "100 ranges"},
      {online.add_ranges(0, 1, depth, nan_pose), "T_world_sensor"},
      {online.add_ranges(0, 1, depth, sheared), "T_world_sensor"},
      {online.add_depth(0, 1, counts, 0.0), "counts_per_metre"},
      {online.add_depth(0, 1, counts, std::nan("")), "counts_per_metre"},
      {online.add_ranges(0, 1, depth), "no pose given"},
      {online.mount(SensorId{SensorKind::Range, 0}, 3, Pose::Identity()), "body 3"},
  };
  for (const Case& c : cases) {
    ASSERT_FALSE(c.status) << c.names;
    EXPECT_NE(c.status.message().find(c.names), std::string::npos) << c.status.message();
  }
  EXPECT_EQ(online.pending(), 0u);
  // The waiting frames are bounded: the third frame of one sensor is refused.
  ASSERT_TRUE(online.add_ranges(0, 2, depth, above(0)));
  ASSERT_TRUE(online.add_ranges(0, 3, depth, above(0)));
  const Status full = online.add_ranges(0, 4, depth, above(0));
  ASSERT_FALSE(full);
  EXPECT_NE(full.message().find("already wait"), std::string::npos) << full.message();
  EXPECT_EQ(online.pending(), 2u);
  EXPECT_TRUE(same_heights(heights(online.outputs()), before));
  EXPECT_EQ(online.outputs().mosaic.rgba, mosaic);
}

TEST(OnlineMapper, DepthCountsAreMetresTimesTheScale) {
  std::vector<std::uint16_t> counts(40 * 30);
  const std::vector<float> depth = floor_depth();
  for (std::size_t i = 0; i < counts.size(); ++i)
    counts[i] = static_cast<std::uint16_t>(std::lround(depth[i] * 5000));
  mapping::OnlineMapper from_counts(builder()), from_metres(builder());
  ASSERT_TRUE(from_counts.add_depth(0, 1, counts, 5000, above(0)));
  ASSERT_TRUE(from_metres.add_ranges(0, 1, depth, above(0)));
  ASSERT_TRUE(from_counts.update(kAll));
  ASSERT_TRUE(from_metres.update(kAll));
  EXPECT_TRUE(same_heights(heights(from_counts.outputs()), heights(from_metres.outputs())));
  std::size_t known = 0;
  for (float h : heights(from_counts.outputs())) known += std::isfinite(h) ? 1 : 0;
  EXPECT_GT(known, 100u);
}

TEST(OnlineMapper, APoseHistoryGivesTheSensorItsPoseAndNeverExtrapolates) {
  const std::vector<float> depth = floor_depth();
  mapping::OnlineMapper online(builder());
  const std::size_t head = online.add_body();
  // The body moves along x at 1 m/s; the sensor sits 1 m above it, looking down.
  for (int k = 0; k <= 10; ++k)
    ASSERT_TRUE(online.push_body_pose(head, 0.01 * k, upright_pose(0.01 * k, 0, 0, 0)));
  const Pose T_body_sensor = above(0);
  ASSERT_TRUE(online.mount(SensorId{SensorKind::Range, 0}, head, T_body_sensor));
  ASSERT_TRUE(online.add_ranges(0, 0.055, depth));
  const Status outside = online.add_ranges(0, 0.2, depth);
  ASSERT_FALSE(outside);
  EXPECT_NE(outside.message().find("outside the history"), std::string::npos) << outside.message();
  ASSERT_TRUE(online.update(kAll));

  auto by_hand = builder();
  const mapping::RangeInput in[] = {{0, depth, upright_pose(0.055, 0, 0, 0) * T_body_sensor}};
  mapping::MapFrame f;
  f.index = 1;
  f.ranges = in;
  ASSERT_TRUE(by_hand->update(f, kAll));
  EXPECT_TRUE(same_heights(heights(online.outputs()), heights(by_hand->outputs())));
}

// The changed box holds every cell that changed, and the first update's is the whole grid.
TEST(OnlineMapper, TheChangedBoxHoldsEveryChangedCell) {
  const std::vector<float> depth = floor_depth();
  mapping::OnlineMapper online(builder());
  const mapping::MapRequest heights_only{false, false, false, true, false, false};
  ASSERT_TRUE(online.add_ranges(0, 1, depth, above(0)));
  ASSERT_TRUE(online.update(heights_only));
  const GridSpec& g = online.outputs().heights.grid;
  const CellBox first = online.changed().heights;
  EXPECT_EQ(first.i0, 0u);
  EXPECT_EQ(first.i1, g.width - 1);
  EXPECT_EQ(first.j1, g.height - 1);
  EXPECT_TRUE(online.changed().occupancy.empty());  // not asked for

  const std::vector<float> before = heights(online.outputs());
  ASSERT_TRUE(online.add_ranges(0, 2, depth, above(0.3)));  // the box corner moves 0.3 m
  ASSERT_TRUE(online.update(heights_only));
  const CellBox box = online.changed().heights;
  const std::vector<float> after = heights(online.outputs());
  std::size_t changed = 0;
  for (std::uint32_t j = 0; j < g.height; ++j)
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const float a = before[g.index(i, j)], b = after[g.index(i, j)];
      if (a == b || (std::isnan(a) && std::isnan(b))) continue;
      ++changed;
      EXPECT_TRUE(i >= box.i0 && i <= box.i1 && j >= box.j0 && j <= box.j1) << i << "," << j;
    }
  EXPECT_GT(changed, 0u);
  EXPECT_LT((box.i1 - box.i0 + 1) * (box.j1 - box.j0 + 1), g.cell_count());

  ASSERT_TRUE(online.add_ranges(0, 3, depth, above(0.3)));  // the same frame again
  ASSERT_TRUE(online.update(heights_only));
  EXPECT_TRUE(online.changed().heights.empty());
}

}  // namespace
}  // namespace stepmap
