// Depth-path kernels against their oracle (reference/depth_points.h) on random inputs: the point
// transform within a stated tolerance, the scatter-max bit-exact on the same points (heavy
// contention, negative heights, -0 and +0), forced staging, and bad frames refused.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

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

struct DepthCase {
  CameraModel camera;
  DepthKind kind = DepthKind::kRadial;
  std::vector<std::array<float, 4>> rays;
  std::vector<float> depth, offsets;
  Pose T_world_cam = Pose::Identity();
  float near = 0.3f, far = 7.5f;
  PointFilters filters;       // each on in half the cases
  bool surface = false;       // ranges of a smooth surface rather than independent random ones
  std::vector<BodyBox> body;  // the body filter's boxes, in a third of the cases
  GridSpec grid;
};

DepthCase random_case(test::Prng& rng, std::uint32_t w, std::uint32_t h) {
  DepthCase c;
  c.camera.width = w;
  c.camera.height = h;
  c.camera.fx = rng.uniform(0.6, 1.2) * w;
  c.camera.fy = c.camera.fx * rng.uniform(0.9, 1.1);
  c.camera.cx = (w - 1) / 2.0 + rng.uniform(-3, 3);
  c.camera.cy = (h - 1) / 2.0 + rng.uniform(-3, 3);
  c.camera.distortion.k1 = rng.uniform(-0.3, 0.1);
  c.camera.distortion.k2 = rng.uniform(-0.05, 0.1);
  c.kind = rng.uniform() < 0.5 ? DepthKind::kRadial : DepthKind::kZ;
  c.rays = depth_ray_table(c.camera, c.kind);
  c.near = static_cast<float>(rng.uniform(0.1, 0.5));
  c.far = static_cast<float>(rng.uniform(3, 8));
  c.filters.flying_jump = rng.uniform() < 0.5 ? 0.0f : static_cast<float>(rng.uniform(0.01, 0.2));
  c.filters.steep_cos = rng.uniform() < 0.5 ? 0.0f : static_cast<float>(rng.uniform(0.2, 0.7));
  // Half the frames are independent random ranges (every slope, every jump); half are a surface
  // seen by a sensor (a slanted floor with a raised step and a little noise), where the filters
  // make real decisions on whole regions.
  c.surface = rng.uniform() < 0.5;
  const bool surface = c.surface;
  const double base = rng.uniform(0.8, 2.0), slope = rng.uniform(0.5, 3.0);
  for (std::uint32_t i = 0; i < w * h; ++i) {
    const double u = rng.uniform();
    const std::uint32_t x = i % w, y = i / w;
    // Mostly valid ranges, plus every kind of bad pixel a sensor produces.
    float d = static_cast<float>(rng.uniform(0.2, 9.0));
    if (surface) {
      d = static_cast<float>(base + slope * (h - y) / h - (x > w / 2 ? 0.3 : 0.0) +
                             rng.normal() * 0.002);
    }
    if (u < 0.04)
      d = kNaN;
    else if (u < 0.06)
      d = 0.0f;
    else if (u < 0.08)
      d = -1.0f;
    else if (u < 0.09)
      d = std::numeric_limits<float>::infinity();
    else if (u < 0.10)
      d = 1e30f;
    c.depth.push_back(d);
  }
  if (rng.uniform() < 0.5) {
    for (std::uint32_t i = 0; i < w * h; ++i)
      c.offsets.push_back(static_cast<float>(rng.uniform(-0.02, 0.02)));
  }
  // A head-height sensor looking down and ahead, somewhere on a 4 m floor.
  const double yaw = rng.uniform(-3.14, 3.14), pitch = rng.uniform(0.5, 1.4);
  c.T_world_cam.linear() =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(-std::numbers::pi / 2 - pitch, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  c.T_world_cam.translation() =
      Eigen::Vector3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0.4, 1.6));
  c.grid = *grid_from_extent(-6, -6, 12, 12, rng.uniform() < 0.5 ? 0.02 : 0.05);
  if (rng.uniform() < 0.34) {
    // Boxes around points the frame holds, so the filter drops some: centred on the world points
    // of random valid pixels, 0.05 .. 0.6 m a side, at any orientation.
    std::vector<reference::Point4> points;
    reference::depth_points(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far, points);
    const std::uint32_t boxes = 1 + rng.below(12);
    for (std::uint32_t b = 0; b < boxes * 20 && c.body.size() < boxes; ++b) {
      const auto& q = points[rng.below(static_cast<std::uint32_t>(points.size()))];
      if (q[3] == 0) continue;
      BodyBox box;
      box.T_world_box.linear() =
          Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal())
              .normalized()
              .toRotationMatrix();
      box.T_world_box.translation() = Eigen::Vector3d(q[0], q[1], q[2]);
      box.size =
          Eigen::Vector3d(rng.uniform(0.05, 0.6), rng.uniform(0.05, 0.6), rng.uniform(0.05, 0.6));
      c.body.push_back(box);
    }
    c.filters.body_margin = static_cast<float>(rng.uniform(0, 0.05));
  }
  return c;
}

class DepthConformance : public test::VulkanTest {
 protected:
  // Which scatter-max path the kernels are made with: the portable one unless a parameterized
  // test below forces each in turn (Auto would leave the portable path untested on lavapipe).
  kernels::ScatterRequest request_ = kernels::ScatterRequest::Portable;

  void expect_path(const kernels::ScatterMaxKernel& k) const {
    if (request_ == kernels::ScatterRequest::Portable) {
      EXPECT_EQ(k.path(), kernels::ScatterPath::OrderedUint);
    } else if (request_ == kernels::ScatterRequest::Native) {
      EXPECT_EQ(k.path(), kernels::ScatterPath::NativeFloat);
    }
  }
  struct Output {
    std::vector<reference::Point4> points;
    std::vector<std::uint32_t> heights, counts;
  };
  // Kernels a run goes through instead of new ones (made for the case's camera and grid).
  struct Reuse {
    kernels::DepthPointsKernel* points;
    kernels::ScatterMaxKernel* scatter;
  };
  // `fused`: the point kernel scatters into the frame grid itself, with no scatter dispatch.
  Output run_kernels(vk::Context& ctx, const DepthCase& c, const Reuse* reuse, bool fused) {
    Output out;
    Result<kernels::DepthPointsKernel> made_points =
        reuse ? make_error("reused")
              : kernels::DepthPointsKernel::create(ctx, c.rays, c.camera.width);
    if (!reuse && !made_points.ok()) {
      ADD_FAILURE() << made_points.message();
      return out;
    }
    kernels::DepthPointsKernel* points = reuse ? reuse->points : &*made_points;
    Result<kernels::ScatterMaxKernel> made_scatter =
        reuse ? make_error("reused")
              : kernels::ScatterMaxKernel::create(ctx, c.grid, points->points(), points->pixels(),
                                                  request_);
    if (!reuse && !made_scatter.ok()) {
      ADD_FAILURE() << made_scatter.message();
      return out;
    }
    kernels::ScatterMaxKernel* scatter = reuse ? reuse->scatter : &*made_scatter;
    expect_path(*scatter);
    auto rec = vk::FrameRecorder::create(ctx);
    EXPECT_TRUE(rec.ok() && rec->begin().ok());
    EXPECT_TRUE(rec->fill(points->points(), 0xDEADBEEFu).ok());  // poison
    EXPECT_TRUE(rec->fill(scatter->heights_buffer(), 0xDEADBEEFu).ok());
    EXPECT_TRUE(rec->fill(scatter->counts_buffer(), 0xDEADBEEFu).ok());
    const Status s1 = points->record(*rec, c.depth, c.offsets, c.T_world_cam, c.near, c.far,
                                     c.filters, c.body, fused ? scatter : nullptr);
    EXPECT_TRUE(s1.ok()) << (s1.ok() ? "" : s1.message());
    if (!fused) {
      EXPECT_TRUE(scatter->record(*rec, points->pixels()).ok());
    }
    EXPECT_TRUE(rec->download(points->points()).ok());
    EXPECT_TRUE(scatter->record_download(*rec).ok());
    auto stats = rec->submit_and_wait();
    EXPECT_TRUE(stats.ok()) << (stats.ok() ? "" : stats.message());
    const auto bytes = points->points().host_bytes();
    out.points.resize(points->pixels());
    std::memcpy(out.points.data(), bytes.data(), out.points.size() * sizeof(reference::Point4));
    out.heights = scatter->heights();
    out.counts.assign(scatter->counts().begin(), scatter->counts().end());
    return out;
  }

  void check_case(vk::Context& ctx, const DepthCase& c, const Reuse* reuse = nullptr) {
    const Output k = run_kernels(ctx, c, reuse, false);
    // The fused scatter gives the same points and the same frame grid, bit for bit.
    {
      const Output f = run_kernels(ctx, c, reuse, true);
      ASSERT_EQ(f.points.size(), k.points.size());
      ASSERT_EQ(std::memcmp(f.points.data(), k.points.data(),
                            k.points.size() * sizeof(reference::Point4)),
                0)
          << "the fused kernel's points differ";
      ASSERT_EQ(f.heights, k.heights) << "the fused scatter's heights differ";
      ASSERT_EQ(f.counts, k.counts) << "the fused scatter's counts differ";
    }
    std::vector<reference::Point4> ref;
    reference::depth_points(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far, ref,
                            c.filters, c.camera.width, c.body);
    // The steep-surface test is a threshold on a slope the kernel computes in float from
    // differences of neighbouring points (cancellation: relative error about 1e-7 * |p| / |t|,
    // with neighbours at least range / (1.2 * width) apart, so <= 1e-4 at 640 px). Pixels whose
    // double-precision slope lies within 2e-3 of the threshold may fall either way; they are
    // excused from the validity comparison, and counted.
    std::vector<double> normal_z;
    if (c.filters.steep_cos > 0) {
      normal_z = reference::surface_normal_z(c.depth, c.rays, c.offsets, c.T_world_cam, c.near,
                                             c.far, c.camera.width);
    }
    // The body test compares the kernel's float point, moved into each box in float, with the
    // box's faces: points within 1e-4 m of a face (30x the point tolerance below, plus the
    // transform's own rounding) may fall either way, and are excused too.
    std::vector<reference::Point4> unfiltered;
    if (!c.body.empty()) {
      reference::depth_points(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far, unfiltered,
                              c.filters, c.camera.width);
    }
    const auto borderline = [&](std::size_t i) {
      if (!normal_z.empty() && std::abs(normal_z[i] - c.filters.steep_cos) < 2e-3) return true;
      if (unfiltered.empty() || unfiltered[i][3] == 0) return false;
      const Eigen::Vector3d q(unfiltered[i][0], unfiltered[i][1], unfiltered[i][2]);
      return std::abs(reference::depth_inside_body(q, c.body, c.filters.body_margin)) < 1e-4;
    };
    if (!c.body.empty()) {
      std::size_t on_body = 0;
      for (std::size_t i = 0; i < ref.size(); ++i)
        on_body += unfiltered[i][3] != 0 && ref[i][3] == 0;
      std::printf("%zu body boxes drop %zu points\n", c.body.size(), on_body);
    }
    std::size_t excused = 0;
    // Tolerance: the kernel works in float (a product and a 3-term dot product, possibly fused),
    // the oracle in double; at most a few float ulps of the magnitudes involved, i.e.
    // 1e-6 * (1 + |t|_1 + 3 d |ray|_inf) metres per coordinate.
    const double t1 = c.T_world_cam.translation().cwiseAbs().sum();
    std::size_t valid = 0, worst = 0;
    double worst_excess = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      if (k.points[i][3] != ref[i][3] && borderline(i)) {
        ++excused;
        continue;
      }
      ASSERT_EQ(k.points[i][3], ref[i][3])
          << "validity differs at pixel " << i << " (depth " << c.depth[i] << ")";
      if (ref[i][3] == 0.0f) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(k.points[i][0]) |
                      std::bit_cast<std::uint32_t>(k.points[i][1]) |
                      std::bit_cast<std::uint32_t>(k.points[i][2]),
                  0u)
            << "an invalid pixel must be all zero (pixel " << i << ")";
        continue;
      }
      ++valid;
      const double ray =
          std::max({std::abs(c.rays[i][0]), std::abs(c.rays[i][1]), std::abs(c.rays[i][2])});
      const double tolerance = 1e-6 * (1.0 + t1 + 3.0 * std::abs(c.depth[i]) * ray);
      for (int a = 0; a < 3; ++a) {
        const double excess =
            std::abs(static_cast<double>(k.points[i][static_cast<std::size_t>(a)]) -
                     ref[i][static_cast<std::size_t>(a)]) -
            tolerance;
        if (excess > worst_excess) {
          worst_excess = excess;
          worst = i;
        }
      }
    }
    EXPECT_LE(worst_excess, 0.0) << "worst pixel " << worst << ": kernel (" << k.points[worst][0]
                                 << ", " << k.points[worst][1] << ", " << k.points[worst][2]
                                 << ") reference (" << ref[worst][0] << ", " << ref[worst][1]
                                 << ", " << ref[worst][2] << ")";
    // Independent random ranges have random slopes, so the steep-surface filter drops most of
    // them; otherwise most pixels are valid (the flying-pixel filter, when on, drops many). On a
    // small image (the 33 x 7 case) random body boxes and invalid draws can leave fewer than a
    // tenth by chance: a seed did, 22 of 231, so the count is checked on images of 1000 pixels
    // or more.
    if ((c.surface || c.filters.steep_cos == 0) && ref.size() >= 1000) {
      EXPECT_GT(valid, ref.size() / 10);
    }
    EXPECT_LE(excused, ref.size() / 200 + 1) << "too many pixels near the steep threshold";
    if (excused > 0) std::printf("%zu pixels at a filter's threshold excused\n", excused);
    // Scatter-max on the kernel's own points: bit-exact.
    std::vector<std::uint32_t> heights, counts;
    reference::scatter_max_heights(k.points, c.grid, heights, counts);
    std::size_t filled = 0;
    for (std::size_t cell = 0; cell < heights.size(); ++cell) {
      ASSERT_EQ(k.heights[cell], heights[cell]) << "cell " << cell;
      ASSERT_EQ(k.counts[cell], counts[cell]) << "cell " << cell;
      filled += heights[cell] != 0;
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
  // Widths that take each row length of the point kernel: 8 (160, 640), 4 (20), 2 (122), 1.
  const std::pair<std::uint32_t, std::uint32_t> sizes[] = {{160, 124}, {97, 61}, {640, 480}, {1, 1},
                                                           {33, 7},    {20, 11}, {122, 7}};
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
  expect_path(*scatter);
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
// then the unknown-aware median in both window sizes: all exact against the reference.
TEST_P(DepthScatterPath, MergeAndMedianMatchTheReferenceExactly) {
  for (std::uint64_t seed : test::test_seeds({111, 112})) {
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    test::Prng rng(seed);
    const GridSpec grid =
        *grid_from_extent(0, 0, rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5), 0.02);
    const std::uint32_t n = 20000;
    vk::Context& c = ctx();
    auto buffer = vk::StorageBuffer::create(c, VkDeviceSize{n} * 16, vk::HostAccess::Write,
                                            VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
    ASSERT_TRUE(buffer.ok());
    auto scatter = kernels::ScatterMaxKernel::create(c, grid, *buffer, n, request_);
    auto map = kernels::DeviceHeightMap::create(c, grid);
    ASSERT_TRUE(scatter.ok() && map.ok());
    auto merge = kernels::MergeHeightsKernel::create(c, *scatter, *map);
    auto median = kernels::MedianHeightsKernel::create(c, *map);
    ASSERT_TRUE(merge.ok()) << merge.message();
    ASSERT_TRUE(median.ok()) << median.message();
    const bool cumulative = rng.uniform() < 0.5;
    reference::HeightLayers expected{std::vector<float>(grid.cell_count(), kNaN),
                                     std::vector<std::uint32_t>(grid.cell_count(), 0),
                                     std::vector<std::uint32_t>(grid.cell_count(), kNeverSeen)};
    auto rec = vk::FrameRecorder::create(c);
    ASSERT_TRUE(rec.ok() && rec->begin().ok());
    ASSERT_TRUE(map->record_clear(*rec).ok());
    ASSERT_TRUE(rec->submit_and_wait().ok());
    for (std::uint32_t frame = 1; frame <= 2; ++frame) {
      // Points over part of the grid only (so some cells stay unknown), heights -0.2 .. 0.6 m.
      std::vector<reference::Point4> points;
      const double extent = rng.uniform(0.4, 0.9);
      for (std::uint32_t i = 0; i < n; ++i) {
        const float x = static_cast<float>(rng.uniform(0, extent * grid.width_m()));
        const float y = static_cast<float>(rng.uniform(0, extent * grid.height_m()));
        // Scattered single-cell holes inside the observed region (the median's fill case).
        const auto ci = static_cast<long>(x / 0.02f), cj = static_cast<long>(y / 0.02f);
        const bool hole = (ci * 7 + cj * 13) % 23 == 0;
        points.push_back({x, y, static_cast<float>(rng.uniform(-0.2, 0.6)),
                          !hole && rng.uniform() < 0.9 ? 1.0f : 0.0f});
      }
      ASSERT_TRUE(rec->begin().ok());
      ASSERT_TRUE(rec->upload(*buffer, std::as_bytes(std::span(points))).ok());
      ASSERT_TRUE(scatter->record(*rec, n).ok());
      ASSERT_TRUE(merge->record(*rec, frame, cumulative && frame == 2).ok());
      ASSERT_TRUE(rec->submit_and_wait().ok());
      std::vector<std::uint32_t> heights, counts;
      reference::scatter_max_heights(points, grid, heights, counts);
      reference::merge_heights(heights, counts, frame, cumulative && frame == 2, expected);
    }
    ASSERT_TRUE(rec->begin().ok());
    ASSERT_TRUE(map->record_download(*rec).ok());
    ASSERT_TRUE(rec->submit_and_wait().ok());
    const HeightMap got = map->read_heights();
    const auto counts = map->read_counts();
    const auto seen = map->read_last_seen();
    std::size_t known = 0;
    for (std::size_t i = 0; i < grid.cell_count(); ++i) {
      ASSERT_EQ(std::isnan(got.height[i]), std::isnan(expected.height[i])) << "cell " << i;
      if (!std::isnan(got.height[i])) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(got.height[i]),
                  std::bit_cast<std::uint32_t>(expected.height[i]))
            << "cell " << i;
        ++known;
      }
      ASSERT_EQ(counts[i], expected.count[i]) << "cell " << i;
      ASSERT_EQ(seen[i], expected.last_seen[i]) << "cell " << i;
    }
    EXPECT_GT(known, grid.cell_count() / 10);
    EXPECT_LT(known, grid.cell_count());
    for (std::uint32_t radius : {1u, 2u}) {
      const std::uint32_t min_known = radius == 1 ? 5u : 13u;
      ASSERT_TRUE(rec->begin().ok());
      ASSERT_TRUE(median->record(*rec, radius, min_known).ok());
      ASSERT_TRUE(median->record_download(*rec).ok());
      ASSERT_TRUE(rec->submit_and_wait().ok());
      const HeightMap filtered = median->read_filtered();
      std::vector<float> reference_filtered;
      reference::median_heights(got.height, grid, radius, min_known, reference_filtered);
      std::size_t filled = 0;
      for (std::size_t i = 0; i < grid.cell_count(); ++i) {
        ASSERT_EQ(std::isnan(filtered.height[i]), std::isnan(reference_filtered[i]))
            << "radius " << radius << " cell " << i;
        if (std::isnan(reference_filtered[i])) continue;
        ASSERT_EQ(std::bit_cast<std::uint32_t>(filtered.height[i]),
                  std::bit_cast<std::uint32_t>(reference_filtered[i]))
            << "radius " << radius << " cell " << i;
        filled += std::isnan(got.height[i]);
      }
      EXPECT_GT(filled, 0u) << "no hole was filled (radius " << radius << ")";
    }
    EXPECT_FALSE(median->record(*rec, 3, 1).ok());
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
  EXPECT_TRUE(rec->submit_and_wait().ok());  // an empty frame is fine
}

}  // namespace
}  // namespace stepmap
