// Step and box-top estimation on height maps of the `stairs` scene: the simulator's truth map
// (exact geometry, so the estimates must be within the 1 cm), and the rules on hand-made
// maps.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "stepmap/planner/terrain_features.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"

namespace stepmap {
namespace {

TEST(TerrainFeatures, StairsSceneTruth) {
  auto scene = sim::load_scene("stairs");
  ASSERT_TRUE(scene.ok());
  auto traced = sim::TracedScene::build(*scene, 0);
  ASSERT_TRUE(traced.ok());
  const GridSpec grid = *grid_from_extent(-2, -2, 4, 4, 0.01);
  const HeightMap heights = sim::truth_height_map(*traced, grid, 3);
  TerrainFeatureOptions options;
  options.cell_coverage = 2.0 / 3.0;  // the maximum over 3 x 3 samples a cell
  const auto regions = flat_regions(heights, options);
  ASSERT_GE(regions.size(), 5u);
  // From the robot's start, heading +x along y = -0.6: the four steps of 0.10 x 0.30 x 1.00.
  const auto steps = stair_steps(regions, -1.5, -0.6, 0.0);
  ASSERT_EQ(steps.size(), 4u);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    std::printf("step %zu: rise %.4f height %.4f depth %.4f width %.4f\n", k, steps[k].rise,
                steps[k].height, steps[k].depth, steps[k].width);
    EXPECT_NEAR(steps[k].rise, 0.10, 0.01);
    EXPECT_NEAR(steps[k].height, 0.10 * (k + 1), 0.01);
    EXPECT_NEAR(steps[k].depth, 0.30, 0.01);
    EXPECT_NEAR(steps[k].width, 1.00, 0.01);
  }
  // The table top: 1.20 x 0.70 at 0.72 m, centred at (-0.2, 0.9).
  const FlatRegion* table = nullptr;
  for (const FlatRegion& r : regions) {
    if (std::abs(r.height - 0.72) < 0.01) table = &r;
  }
  ASSERT_NE(table, nullptr);
  std::printf("table top: %.4f x %.4f at %.4f, centre (%.3f, %.3f)\n", table->length, table->width,
              table->height, table->cx, table->cy);
  EXPECT_NEAR(table->length, 1.20, 0.01);
  EXPECT_NEAR(table->width, 0.70, 0.01);
  EXPECT_NEAR(table->cx, -0.20, 0.01);
  EXPECT_NEAR(table->cy, 0.90, 0.01);
  EXPECT_NEAR(std::abs(table->orientation), 0.0, 0.02);
}

TEST(TerrainFeatures, RotatedBoxTopAndNoise) {
  // A 0.5 x 0.3 box top at 0.25 m rotated 30 degrees, drawn cell by cell, plus unknown cells
  // and a speck of noise too small to be a region.
  const GridSpec grid = *grid_from_extent(-1, -1, 2, 2, 0.005);
  HeightMap map = HeightMap::filled(grid, 0.0f);
  const double a = 30.0 * std::numbers::pi / 180.0;
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const double x = grid.cell_centre_x(i) - 0.1, y = grid.cell_centre_y(j) + 0.2;
      const double u = x * std::cos(a) + y * std::sin(a), v = -x * std::sin(a) + y * std::cos(a);
      if (std::abs(u) < 0.25 && std::abs(v) < 0.15) map.at(i, j) = 0.25f;
      if (i % 50 == 0 && j % 37 == 0) map.at(i, j) = std::nanf("");
    }
  }
  map.at(20, 20) = map.at(21, 20) = 0.4f;
  TerrainFeatureOptions options;
  options.cell_coverage = 0;  // drawn at cell centres
  const auto regions = flat_regions(map, options);
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_NEAR(regions[0].length, 0.5, 0.01);
  EXPECT_NEAR(regions[0].width, 0.3, 0.01);
  EXPECT_NEAR(regions[0].orientation, a, 0.02);
  EXPECT_NEAR(regions[0].cx, 0.1, 0.005);
  EXPECT_NEAR(regions[0].cy, -0.2, 0.005);
  EXPECT_TRUE(stair_steps(regions, 0.1, -0.2, 0.0).empty());  // behind the start point
}

// A max-height map of dense points: a cell takes the top's height when a point of the top lands
// in it, so the region is the top grown by the cells straddling its edges. The points here lie
// on a 1 mm lattice over the top, at random sizes, angles
// and placements against the cells; every tenth top lies along the cell rows with its edges on
// cell boundaries (as the stairs scene's do). The first-order rim correction this fit replaced
// came out up to 1.0 cm long on the mapped lab boxes.
TEST(TerrainFeatures, ExtentsOfTopsGrownByTheStraddlingCells) {
  const GridSpec grid = *grid_from_extent(-1, -1, 2, 2, 0.01);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst_rotated = 0, worst_aligned = 0, sum = 0;
  int n = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const bool aligned = trial % 10 == 0;
    const double length = aligned ? 0.01 * std::round(30 + 40 * unit(rng)) : 0.3 + 0.4 * unit(rng);
    const double width = aligned ? 0.01 * std::round(15 + 15 * unit(rng)) : 0.15 + 0.15 * unit(rng);
    const double angle = aligned ? 0.0 : (unit(rng) - 0.5) * std::numbers::pi;
    const double cx = aligned ? 0.5 * std::fmod(length * 100, 2.0) * 0.01 : 0.2 * (unit(rng) - 0.5);
    const double cy = aligned ? 0.5 * std::fmod(width * 100, 2.0) * 0.01 : 0.2 * (unit(rng) - 0.5);
    const double c = std::cos(angle), s = std::sin(angle);
    HeightMap map = HeightMap::filled(grid, 0.0f);
    const double spacing = 0.001, pu = spacing * unit(rng), pv = spacing * unit(rng);
    for (double u = -length / 2 + pu; u < length / 2; u += spacing) {
      for (double v = -width / 2 + pv; v < width / 2; v += spacing) {
        const double x = cx + u * c - v * s, y = cy + u * s + v * c;
        const auto i = static_cast<std::uint32_t>(std::floor((x - grid.x0) / grid.resolution));
        const auto j = static_cast<std::uint32_t>(std::floor((y - grid.y0) / grid.resolution));
        map.at(i, j) = 0.2f;
      }
    }
    const auto regions = flat_regions(map);
    ASSERT_EQ(regions.size(), 1u) << "trial " << trial;
    // Points a spacing apart at a random phase span the top less one spacing, on average.
    for (const double e :
         {regions[0].length - (length - spacing), regions[0].width - (width - spacing)}) {
      double& worst = aligned ? worst_aligned : worst_rotated;
      worst = std::max(worst, std::abs(e));
      sum += e;
      ++n;
    }
  }
  std::printf(
      "grown tops: worst %.2f mm rotated, %.2f mm along the rows; mean %.2f mm over %d "
      "extents\n",
      1e3 * worst_rotated, 1e3 * worst_aligned, 1e3 * sum / n, n);
  // Along the rows with its edges on cell boundaries the region is the top itself, the end of
  // what the raster allows; the estimate is then half a cell short, by design.
  EXPECT_LT(worst_rotated, 0.004);
  EXPECT_LT(worst_aligned, 0.006);
  EXPECT_LT(std::abs(sum / n), 0.001);
}

}  // namespace
}  // namespace stepmap
