// Depth-path kernels against their oracle (reference/depth_points.h) on random inputs, with the
// cases, comparisons and tolerances of conformance/depth_points.h (stepmap conformance runs the
// same): the point transform within its tolerance, the scatter-max bit-exact on the same points;
// and what only a test can check: every filter set through one kernel, both atomic paths forced,
// heavy contention (negative heights, -0 and +0), forced staging, and bad frames refused.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "stepmap/conformance/depth_points.h"
#include "stepmap/conformance/merge_heights.h"
#include "stepmap/core/depth_rays.h"
#include "stepmap/kernels/depth_points.h"
#include "stepmap/kernels/device_height_map.h"
#include "stepmap/kernels/median_heights.h"
#include "stepmap/kernels/merge_heights.h"
#include "stepmap/reference/depth_points.h"
#include "stepmap/reference/median_heights.h"
#include "stepmap/reference/merge_heights.h"
#include "stepmap/reference/scatter_max_heights.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/tests/prng.h"
#include "stepmap/tests/vulkan_fixture.h"

namespace stepmap {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(OrderedHeights, PreserveOrderAndFoldNegativeZero) {
  test::Prng rng(71);
  std::vector<float> values{-1e30f,
                            -5.0f,
                            -1e-30f,
                            -0.0f,
                            0.0f,
                            1e-40f,
                            1e-30f,
                            0.5f,
                            3.0f,
                            1e30f,
                            -std::numeric_limits<float>::infinity(),
                            std::numeric_limits<float>::infinity()};
  for (int i = 0; i < 2000; ++i) values.push_back(static_cast<float>(rng.uniform(-10, 10)));
  for (float a : values) {
    EXPECT_GT(ordered_height(a), 0u);  // 0 stays "no point"
    EXPECT_EQ(height_from_ordered(ordered_height(a)), a == 0.0f ? 0.0f : a);
    for (int k = 0; k < 3; ++k) {
      const float b = values[rng.below(static_cast<std::uint32_t>(values.size()))];
      EXPECT_EQ(a < b, ordered_height(a) < ordered_height(b)) << a << " vs " << b;
    }
  }
  EXPECT_EQ(ordered_height(-0.0f), ordered_height(0.0f));
  EXPECT_FALSE(std::signbit(height_from_ordered(ordered_height(-0.0f))));
}

using conformance::DepthCase;

DepthCase random_case(test::Prng& rng, std::uint32_t w, std::uint32_t h) {
  return conformance::random_depth_case(rng, w, h);
}

class DepthConformance : public test::VulkanTest {
 protected:
  // Which scatter-max path the kernels are made with: the portable one unless a parameterized
  // test below forces each in turn (Auto would leave the portable path untested on lavapipe).
  kernels::ScatterRequest request_ = kernels::ScatterRequest::Portable;

  void expect_path(kernels::ScatterPath path) const {
    if (request_ == kernels::ScatterRequest::Portable) {
      EXPECT_EQ(path, kernels::ScatterPath::OrderedUint);
    } else if (request_ == kernels::ScatterRequest::Native) {
      EXPECT_EQ(path, kernels::ScatterPath::NativeFloat);
    }
  }
  using Output = conformance::DepthOutput;
  using Reuse = conformance::DepthKernels;
  Output run_kernels(vk::Context& ctx, const DepthCase& c, const Reuse* reuse, bool fused) {
    auto out = conformance::run_depth_kernels(ctx, c, request_, fused, reuse);
    EXPECT_TRUE(out.ok()) << (out.ok() ? "" : out.message());
    if (!out.ok()) return {};
    expect_path(out->path);
    return std::move(*out);
  }

  // The suite's measures of both kernels on `c` (separate and fused scatter), and that the case
  // exercised them: most pixels valid on a surface (or without the steep filter), cells filled.
  void check_case(vk::Context& ctx, const DepthCase& c, const Reuse* reuse = nullptr) {
    const Output k = run_kernels(ctx, c, reuse, false);
    const Output f = run_kernels(ctx, c, reuse, true);
    ASSERT_EQ(k.points.size(), std::size_t{c.camera.width} * c.camera.height);
    for (const auto& m : conformance::depth_points_measures(c, k, f))
      EXPECT_LE(m.value, m.limit) << m.name;
    for (const auto& m : conformance::scatter_max_measures(c, k))
      EXPECT_LE(m.value, m.limit) << m.name;
    std::size_t valid = 0, filled = 0;
    for (const auto& p : k.points) valid += p[3] != 0;
    for (const auto h : k.heights) filled += h != 0;
    // Independent random ranges have random slopes, so the steep-surface filter drops most of
    // them; otherwise most pixels are valid (the flying-pixel filter, when on, drops many). On a
    // small image random body boxes and invalid draws can leave fewer than a tenth by chance, so
    // the count is checked on images of 1000 pixels or more.
    if ((c.surface || c.filters.steep_cos == 0) && k.points.size() >= 1000) {
      EXPECT_GT(valid, k.points.size() / 10);
    }
    EXPECT_GT(filled, 0u);
  }
};

// The scatter-max tests run once per atomic path, forced; the native one is a visible skip on a
// device without VK_EXT_shader_atomic_float2.
class DepthScatterPath : public DepthConformance,
                         public ::testing::WithParamInterface<kernels::ScatterRequest> {
 protected:
  void SetUp() override {
    DepthConformance::SetUp();
    if (IsSkipped()) return;
    request_ = GetParam();
    auto path = kernels::choose_scatter_path(ctx().snapshot(), request_);
    if (!path) GTEST_SKIP() << path.message();
    std::printf("scatter-max path: %s\n", std::string(kernels::to_string(*path)).c_str());
  }
};

INSTANTIATE_TEST_SUITE_P(Paths, DepthScatterPath,
                         ::testing::Values(kernels::ScatterRequest::Portable,
                                           kernels::ScatterRequest::Native),
                         [](const auto& param_info) {
                           return param_info.param == kernels::ScatterRequest::Native
                                      ? "NativeFloat"
                                      : "OrderedUint";
                         });

// The point kernel compiles out the stages a frame leaves off (one pipeline variant per set of
// filters and scatter, made when first asked for): one kernel, frames of every set in turn and
// then again in another order, each against the reference, each with and without the fused
// scatter.
TEST_P(DepthScatterPath, OneKernelThroughFramesOfEveryFilterSet) {
  test::Prng rng(41);
  const DepthCase first = random_case(rng, 97, 61);
  auto points = kernels::DepthPointsKernel::create(ctx(), first.rays, first.camera.width);
  ASSERT_TRUE(points.ok()) << points.message();
  auto scatter = kernels::ScatterMaxKernel::create(ctx(), first.grid, points->points(),
                                                   points->pixels(), request_);
  ASSERT_TRUE(scatter.ok()) << scatter.message();
  const Reuse reuse{&*points, &*scatter};
  std::vector<std::uint32_t> order;
  // Every set of the four filters (the scatter's bits are taken by check_case's fused run).
  const std::uint32_t filter_sets = kernels::kStageScatter;
  for (std::uint32_t v = 0; v < filter_sets; ++v) order.push_back(v);
  for (std::uint32_t v = filter_sets; v-- > 0;) order.push_back(v ^ 5u);
  for (const std::uint32_t v : order) {
    SCOPED_TRACE(testing::Message() << "stages " << v);
    DepthCase c = random_case(rng, 97, 61);
    // Body boxes come only with some draws: draw until the case has them when wanted.
    for (int draw = 0; draw < 100 && c.body.empty() == ((v & kernels::kStageBody) != 0); ++draw) {
      c = random_case(rng, 97, 61);
    }
    c.camera = first.camera;
    c.rays = first.rays;
    c.grid = first.grid;
    if (!(v & kernels::kStageBody)) c.body.clear();
    ASSERT_EQ(c.body.empty(), (v & kernels::kStageBody) == 0);
    if (!(v & kernels::kStageOffsets)) c.offsets.clear();
    if ((v & kernels::kStageOffsets) && c.offsets.empty()) c.offsets.assign(c.depth.size(), 0.01f);
    c.filters.flying_jump = (v & kernels::kStageFlying) ? 0.05f : 0.0f;
    c.filters.steep_cos = (v & kernels::kStageSteep) ? 0.4f : 0.0f;
    const layouts::DepthPointsPush push =
        kernels::make_depth_points_push(c.T_world_cam, c.near, c.far, points->pixels(),
                                        !c.offsets.empty(), c.filters, c.camera.width);
    ASSERT_EQ(kernels::depth_points_variant(push) & ~kernels::kStageBody, v & ~kernels::kStageBody);
    layouts::DepthPointsPush fused = push;
    kernels::set_scatter_grid(fused, c.grid);
    ASSERT_EQ(
        kernels::depth_points_variant(fused, kernels::ScatterPath::NativeFloat),
        kernels::depth_points_variant(push) | kernels::kStageScatter | kernels::kStageNativeFloat);
    check_case(ctx(), c, &reuse);
  }
}

TEST_P(DepthScatterPath, RandomFramesPointsAndScatterMax) {
  // The suite's sizes (each row length of the point kernel), and a single pixel.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> sizes(
      std::begin(conformance::kDepthCaseSizes), std::end(conformance::kDepthCaseSizes));
  sizes.emplace_back(1, 1);
  for (std::uint64_t seed : test::test_seeds({1, 2, 3})) {
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    test::Prng rng(seed);
    for (const auto& [w, h] : sizes) {
      SCOPED_TRACE(testing::Message() << "seed " << seed << ", " << w << "x" << h);
      const DepthCase c = random_case(rng, w, h);
      if (w * h == 1) {
        // One pixel: whatever it is, both sides agree (the case may well be invalid), with the
        // same filters and body boxes as the kernel ran.
        const Output k = run_kernels(ctx(), c, nullptr, false);
        std::vector<reference::Point4> ref;
        reference::depth_points(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far, ref,
                                c.filters, c.camera.width, c.body);
        EXPECT_EQ(k.points[0][3], ref[0][3]);
        continue;
      }
      check_case(ctx(), c);
    }
  }
}

TEST_F(DepthConformance, ForcedStagingAgrees) {
  test::Prng rng(81);
  check_case(staged_ctx(), random_case(rng, 160, 124));
}

// Heavy contention: 200 000 points into 4 cells, with negative heights and both zeros; the
// maximum must be exact (the ordered encoding makes atomicMax order-independent).
TEST_P(DepthScatterPath, ScatterMaxUnderHeavyContentionIsExact) {
  const GridSpec grid = *grid_from_extent(0, 0, 0.2, 0.2, 0.1);  // 2 x 2 cells
  test::Prng rng(91);
  std::vector<reference::Point4> points;
  for (int i = 0; i < 200000; ++i) {
    float z = static_cast<float>(rng.uniform(-2, 0.5));
    if (i % 1000 == 0) z = -0.0f;
    if (i % 1001 == 0) z = 0.0f;
    const bool off_grid = i % 97 == 0;
    points.push_back({static_cast<float>(off_grid ? 5.0 : rng.uniform(0, 0.2)),
                      static_cast<float>(rng.uniform(0, 0.2)), z, i % 13 == 0 ? 0.0f : 1.0f});
  }
  // Cell (1, 1) gets only negative heights and -0: its maximum is +0 (from -0 folded).
  for (auto& p : points) {
    if (p[0] >= 0.1f && p[1] >= 0.1f && p[2] > 0) p[2] = -p[2];
  }
  vk::Context& c = ctx();
  auto buffer = vk::StorageBuffer::create(c, points.size() * 16, vk::HostAccess::Write,
                                          VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  ASSERT_TRUE(buffer.ok());
  auto scatter = kernels::ScatterMaxKernel::create(
      c, grid, *buffer, static_cast<std::uint32_t>(points.size()), request_);
  ASSERT_TRUE(scatter.ok()) << scatter.message();
  expect_path(scatter->path());
  auto rec = vk::FrameRecorder::create(c);
  ASSERT_TRUE(rec.ok() && rec->begin().ok());
  ASSERT_TRUE(rec->upload(*buffer, std::as_bytes(std::span(points))).ok());
  ASSERT_TRUE(scatter->record(*rec, static_cast<std::uint32_t>(points.size())).ok());
  ASSERT_TRUE(scatter->record_download(*rec).ok());
  ASSERT_TRUE(rec->submit_and_wait().ok());
  std::vector<std::uint32_t> heights, counts;
  reference::scatter_max_heights(points, grid, heights, counts);
  const std::vector<std::uint32_t> kernel_heights = scatter->heights();
  for (std::size_t cell = 0; cell < 4; ++cell) {
    EXPECT_EQ(kernel_heights[cell], heights[cell]) << "cell " << cell;
    EXPECT_EQ(scatter->counts()[cell], counts[cell]) << "cell " << cell;
    EXPECT_GT(counts[cell], 30000u);
  }
  EXPECT_EQ(height_from_ordered(heights[3]), 0.0f);
  EXPECT_FALSE(std::signbit(height_from_ordered(heights[3])));
}

// Two frames of random points merged into the map (replace, then replace or cumulative max),
// then the unknown-aware median in both window sizes: the suite's cases and measures
// (conformance/merge_heights.h), on each atomic path, and that the cases leave cells unknown and
// fill holes.
TEST_P(DepthScatterPath, MergeAndMedianMatchTheReferenceExactly) {
  for (std::uint64_t seed : test::test_seeds({111, 112})) {
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    test::Prng rng(seed);
    conformance::HeightCase c = conformance::random_height_case(rng, 20000);
    c.request = request_;
    for (std::uint32_t radius : {1u, 2u}) {
      c.radius = radius;
      c.min_known = radius == 1 ? 5u : 13u;
      auto out = conformance::run_height_kernels(ctx(), c);
      ASSERT_TRUE(out.ok()) << out.message();
      for (const auto& m : conformance::merge_heights_measures(c, *out))
        EXPECT_LE(m.value, m.limit) << m.name;
      for (const auto& m : conformance::median_heights_measures(c, *out))
        EXPECT_LE(m.value, m.limit) << m.name << " (radius " << radius << ")";
      std::size_t known = 0, filled = 0;
      for (std::size_t i = 0; i < out->heights.size(); ++i) {
        known += !std::isnan(out->heights[i]);
        filled += std::isnan(out->heights[i]) && !std::isnan(out->filtered[i]);
      }
      EXPECT_GT(known, c.grid.cell_count() / 10);
      EXPECT_LT(known, c.grid.cell_count());
      EXPECT_GT(filled, 0u) << "no hole was filled (radius " << radius << ")";
    }
  }
}

TEST_F(DepthConformance, BadFramesAreRefusedBeforeRecording) {
  test::Prng rng(101);
  const DepthCase c = random_case(rng, 64, 48);
  auto points = kernels::DepthPointsKernel::create(ctx(), c.rays, c.camera.width);
  ASSERT_TRUE(points.ok());
  auto rec = vk::FrameRecorder::create(ctx());
  ASSERT_TRUE(rec.ok() && rec->begin().ok());
  std::vector<float> short_frame(c.depth.begin(), c.depth.end() - 1);
  auto wrong_size = points->record(*rec, short_frame, {}, c.T_world_cam, c.near, c.far);
  ASSERT_FALSE(wrong_size.ok());
  EXPECT_NE(wrong_size.message().find("pixels"), std::string::npos);
  std::vector<float> wrong_mask(10, 0.0f);
  EXPECT_FALSE(points->record(*rec, c.depth, wrong_mask, c.T_world_cam, c.near, c.far).ok());
  Pose bad = c.T_world_cam;
  bad.linear()(0, 0) = kNaN;
  EXPECT_FALSE(points->record(*rec, c.depth, {}, bad, c.near, c.far).ok());
  EXPECT_FALSE(points->record(*rec, c.depth, {}, c.T_world_cam, 5.0f, 1.0f).ok());
  // Body boxes: too many, a degenerate pose, a negative size, a bad margin.
  std::vector<BodyBox> body(kernels::kMaxBodyBoxes + 1);
  for (auto& b : body) b.size = Eigen::Vector3d::Constant(0.1);
  auto too_many = points->record(*rec, c.depth, {}, c.T_world_cam, c.near, c.far, {}, body);
  ASSERT_FALSE(too_many.ok());
  EXPECT_NE(too_many.message().find("body boxes"), std::string::npos) << too_many.message();
  body.resize(2);
  body[1].T_world_box.translation().x() = kNaN;
  EXPECT_FALSE(points->record(*rec, c.depth, {}, c.T_world_cam, c.near, c.far, {}, body).ok());
  body[1] = BodyBox{};
  body[1].size = Eigen::Vector3d(0.1, -0.1, 0.1);
  EXPECT_FALSE(points->record(*rec, c.depth, {}, c.T_world_cam, c.near, c.far, {}, body).ok());
  body[1].size = Eigen::Vector3d::Constant(0.1);
  PointFilters bad_margin;
  bad_margin.body_margin = kNaN;
  EXPECT_FALSE(
      points->record(*rec, c.depth, {}, c.T_world_cam, c.near, c.far, bad_margin, body).ok());
  // The median takes radius 1 or 2 only.
  auto map = kernels::DeviceHeightMap::create(ctx(), c.grid);
  ASSERT_TRUE(map.ok());
  auto median = kernels::MedianHeightsKernel::create(ctx(), *map);
  ASSERT_TRUE(median.ok());
  EXPECT_FALSE(median->record(*rec, 3, 1).ok());
  EXPECT_TRUE(rec->submit_and_wait().ok());  // an empty frame is fine
}

}  // namespace
}  // namespace stepmap
