// Kernel against reference: shaders/warp_ground.comp against reference/warp_ground.cpp, with the
// cases, comparison and tolerances of conformance/warp_ground.h (stepmap conformance runs the
// same), plus what only a test can check: every workgroup configuration on every grid size, the
// class layer, forced staging, two dispatches in one submit, robot boxes and refused frames.
#include <gtest/gtest.h>

#include <cstring>
#include <optional>

#include "prng.h"
#include "stepmap/conformance/warp_ground.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/kernels/warp_ground.h"
#include "stepmap/reference/morph_mask.h"
#include "stepmap/reference/occupancy_from_mask.h"
#include "stepmap/reference/segment_floor.h"
#include "stepmap/reference/warp_ground.h"
#include "vulkan_fixture.h"

namespace stepmap {
namespace {

using conformance::WarpCase;
constexpr std::uint32_t kPoisonRgba = conformance::kWarpPoisonRgba;
constexpr std::uint32_t kPoisonStamp = conformance::kWarpPoisonStamp;

class WarpConformance : public test::VulkanTest {
 protected:
  FloorMosaic run_kernel(vk::Context& ctx, const WarpCase& c, std::uint32_t frame,
                         std::optional<kernels::WarpGroundConfig> config,
                         vk::FrameStats* stats = nullptr) {
    auto m = conformance::run_warp_kernel(ctx, c, frame, config, stats);
    EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.message());
    return m.ok() ? std::move(*m) : FloorMosaic::blank(c.grid);
  }
  static FloorMosaic run_reference(const WarpCase& c, std::uint32_t frame) {
    auto m = conformance::run_warp_reference(c, frame);
    EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.message());
    return m.ok() ? std::move(*m) : FloorMosaic::blank(c.grid);
  }
};

void expect_conforms(const conformance::WarpComparison& r, const std::string& what) {
  SCOPED_TRACE(what);
  std::printf("  %zu/%zu cells written, mask excused %zu, max |d| %d, |d|>1 on %zu\n",
              r.both_written, r.cells, r.mask_excused, r.max_diff, r.diff_over_1);
  EXPECT_GE(r.ref_written, r.cells * 3 / 10) << "case must write at least 30 % of the cells";
  for (const conformance::Measure& m : conformance::warp_measures(r)) {
    EXPECT_LE(m.value, m.limit) << m.name << "; worst cell " << r.worst_cell << ": kernel 0x"
                                << std::hex << r.worst_kernel << " reference 0x"
                                << r.worst_reference;
  }
}

WarpCase draw_case(test::Prng& rng, std::uint32_t w, std::uint32_t h) {
  auto c = conformance::draw_warp_case(rng, w, h);
  if (!c) {
    ADD_FAILURE() << "no random case reached 30 % coverage";
    return conformance::random_warp_case(rng, w, h, 0.5);
  }
  return *c;
}

TEST_F(WarpConformance, RandomCasesAcrossGridSizesAndConfigs) {
  // Every configuration on every size the suite draws from.
  const auto& sizes = conformance::kWarpCaseSizes;
  const auto& configs = conformance::kWarpCaseConfigs;
  for (std::uint64_t seed : test::test_seeds({11, 12, 13})) {
    std::printf("warp conformance seed %llu (replay: STEPMAP_TEST_SEED=%llu)\n",
                static_cast<unsigned long long>(seed), static_cast<unsigned long long>(seed));
    test::Prng rng(seed);
    for (const auto& [w, h] : sizes) {
      const WarpCase c = draw_case(rng, w, h);
      const FloorMosaic ref = run_reference(c, 5);
      for (const auto& config : configs) {
        const std::string what =
            "seed " + std::to_string(seed) + ", grid " + std::to_string(w) + "x" +
            std::to_string(h) + ", camera " + to_string(c.camera) + ", config " +
            (config
                 ? std::to_string(config->workgroup_x) + "x" + std::to_string(config->workgroup_y) +
                       (config->image_layout == kernels::WarpImageLayout::kRgbx8 ? " rgbx8"
                                                                                 : " rgb8")
                 : std::string("default"));
        expect_conforms(conformance::compare_warp(c, run_kernel(ctx(), c, 5, config), ref, 5),
                        what);
      }
    }
  }
}

// With colour classes, the warp writes each written cell's class into the mosaic's class layer:
// exactly the reference segmentation's value (without the robot) of the colour the kernel wrote,
// since the class is a function of the colour alone. Cells never written keep the class layer's
// poison, and cells written by the first frame only keep its class through the second (whose
// four-cell groups mix written and kept cells at the edge of its view).
TEST_F(WarpConformance, ClassLayerHoldsEachWrittenColoursClass) {
  constexpr std::uint32_t kPoisonClasses = 0xEEEEEEEEu;
  const std::pair<std::uint32_t, std::uint32_t> sizes[] = {{37, 29}, {100, 37}, {333, 250}};
  for (std::uint64_t seed : test::test_seeds({21, 22, 23})) {
    std::printf("class layer seed %llu\n", static_cast<unsigned long long>(seed));
    test::Prng rng(seed);
    for (const auto& [w, h] : sizes) {
      const WarpCase c = draw_case(rng, w, h);
      Pose moved = c.T_world_cam;
      moved.translation() += Eigen::Vector3d(0.37 * c.grid.width_m(), 0.21 * c.grid.height_m(), 0);
      // Classes around the colours of random cells of the reference's mosaic after both frames,
      // so that cells surely fall in them (a random image pixel may lie outside both views).
      FloorMosaic ref = run_reference(c, 5);
      (void)reference::warp_ground(c.image, c.camera, moved, 6, ref);
      std::vector<std::size_t> ref_written;
      for (std::size_t cell = 0; cell < ref.last_seen.size(); ++cell)
        if (ref.last_seen[cell] != kPoisonStamp) ref_written.push_back(cell);
      ASSERT_FALSE(ref_written.empty());
      std::vector<ColourClass> classes(1 +
                                       rng.below(static_cast<std::uint32_t>(kMaxColourClasses)));
      for (ColourClass& k : classes) {
        const std::uint32_t rgba =
            ref.rgba[ref_written[rng.below(static_cast<std::uint32_t>(ref_written.size()))]];
        const Yuv yuv = rgb_to_yuv(channel_of(rgba, 0), channel_of(rgba, 1), channel_of(rgba, 2));
        const int centre[3] = {yuv.y, yuv.u, yuv.v};
        const int half = 4 + static_cast<int>(rng.below(30));
        for (int ch = 0; ch < 3; ++ch) {
          k.lo[ch] = static_cast<std::uint8_t>(std::max(0, centre[ch] - half));
          k.hi[ch] = static_cast<std::uint8_t>(std::min(255, centre[ch] + half));
        }
      }
      vk::Context& vc = ctx();
      auto mosaic = kernels::DeviceFloorMosaic::create(vc, c.grid, classes);
      ASSERT_TRUE(mosaic.ok()) << mosaic.message();
      auto kernel = kernels::WarpGroundKernel::create(vc, c.camera, *mosaic);
      ASSERT_TRUE(kernel.ok()) << kernel.message();
      auto rec = vk::FrameRecorder::create(vc);
      ASSERT_TRUE(rec.ok() && rec->begin().ok());
      ASSERT_TRUE(rec->fill(mosaic->rgba(), kPoisonRgba).ok());
      ASSERT_TRUE(rec->fill(mosaic->last_seen(), kPoisonStamp).ok());
      ASSERT_TRUE(rec->fill(mosaic->class_layer(), kPoisonClasses).ok());
      ASSERT_TRUE(mosaic->record_class_table(*rec).ok());
      ASSERT_TRUE(kernel->record(*rec, c.image, c.T_world_cam, 5).ok());
      const bool second = kernel->record(*rec, c.image, moved, 6).ok();
      ASSERT_TRUE(mosaic->record_download(*rec).ok());
      ASSERT_TRUE(mosaic->record_download_classes(*rec).ok());
      ASSERT_TRUE(rec->submit_and_wait().ok());
      const FloorMosaic m = mosaic->read();
      const auto layer = mosaic->read_classes();
      const auto expected =
          reference::segment_floor(m.rgba, m.last_seen, c.grid.width, c.grid, classes);
      std::size_t written = 0, in_class = 0, by_first = 0;
      for (std::size_t cell = 0; cell < layer.size(); ++cell) {
        if (m.last_seen[cell] == kPoisonStamp) {
          ASSERT_EQ(layer[cell], kPoisonClasses & 0xFFu) << "never-written cell " << cell;
          continue;
        }
        ++written;
        in_class += expected[cell] >= reference::kSegmentClass0;
        by_first += m.last_seen[cell] == 5;
        ASSERT_EQ(layer[cell], expected[cell])
            << "cell " << cell << " colour 0x" << std::hex << m.rgba[cell];
      }
      std::printf(
          "  %ux%u, %zu classes: %zu cells written (%zu by the first frame only%s), %zu in a "
          "class\n",
          w, h, classes.size(), written, by_first, second ? "" : "; second frame refused",
          in_class);
      EXPECT_GT(written, c.grid.cell_count() * 3 / 10);
      EXPECT_GT(in_class, 0u);
    }
  }
}

TEST_F(WarpConformance, LargeGrid) {
  test::Prng rng(test::test_seeds({21}).front());
  const WarpCase c = draw_case(rng, 1000, 1000);
  expect_conforms(
      conformance::compare_warp(c, run_kernel(ctx(), c, 9, std::nullopt), run_reference(c, 9), 9),
      "1000x1000");
}

// Forced staging on lavapipe: the same results, and the bytes really went through transfer
// copies (image up, both mosaic layers down) while the device memory was never mapped.
TEST_F(WarpConformance, ForcedStagingCopiesAndAgrees) {
  test::Prng rng(test::test_seeds({31}).front());
  const WarpCase c = draw_case(rng, 120, 90);
  vk::FrameStats direct_stats, staged_stats;
  const FloorMosaic direct = run_kernel(ctx(), c, 3, std::nullopt, &direct_stats);
  const FloorMosaic staged = run_kernel(staged_ctx(), c, 3, std::nullopt, &staged_stats);
  EXPECT_EQ(direct.rgba, staged.rgba);
  EXPECT_EQ(direct.last_seen, staged.last_seen);
  const std::uint64_t image_bytes = c.image.size_bytes();
  const std::uint64_t layer_bytes = c.grid.cell_count() * 4;
  EXPECT_EQ(staged_stats.transfer_copies, 3u);
  EXPECT_EQ(staged_stats.bytes_through_staging, image_bytes + 2 * layer_bytes);
  EXPECT_EQ(staged_stats.bytes_host_to_device, image_bytes);
  EXPECT_EQ(staged_stats.bytes_device_to_host, 2 * layer_bytes);
  if (ctx().snapshot().type == vk::DeviceType::Cpu) {
    EXPECT_EQ(direct_stats.transfer_copies, 0u) << "lavapipe memory is mappable: no staging needed";
  }
  expect_conforms(conformance::compare_warp(c, staged, run_reference(c, 3), 3), "staged");
}

// Two frames in one submit: the barrier between the dispatches orders the writes, so the
// second frame's cells win where they overlap, as with the reference applied in turn.
TEST_F(WarpConformance, TwoDispatchesInOneSubmitApplyInOrder) {
  test::Prng rng(test::test_seeds({41}).front());
  WarpCase a = draw_case(rng, 200, 160);
  WarpCase b = a;
  b.T_world_cam = conformance::camera_pose(
      a.T_world_cam.translation() + Eigen::Vector3d(0.05, 0.03, 0), 0.1, 0.9, 0.02);
  b.T_world_cam.linear() =
      (Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitZ()) * a.T_world_cam.linear());
  for (auto& px : b.image.pixels) px = rng.byte();

  auto mosaic = kernels::DeviceFloorMosaic::create(ctx(), a.grid);
  ASSERT_TRUE(mosaic.ok());
  auto kernel = kernels::WarpGroundKernel::create(ctx(), a.camera, *mosaic);
  ASSERT_TRUE(kernel.ok());
  auto kernel_b = kernels::WarpGroundKernel::create(ctx(), b.camera, *mosaic);
  ASSERT_TRUE(kernel_b.ok());
  auto rec = vk::FrameRecorder::create(ctx());
  ASSERT_TRUE(rec.ok());
  ASSERT_TRUE(rec->begin().ok());
  ASSERT_TRUE(rec->fill(mosaic->rgba(), kPoisonRgba).ok());
  ASSERT_TRUE(rec->fill(mosaic->last_seen(), kPoisonStamp).ok());
  ASSERT_TRUE(kernel->record(*rec, a.image, a.T_world_cam, 1).ok());
  ASSERT_TRUE(kernel_b->record(*rec, b.image, b.T_world_cam, 2).ok());
  ASSERT_TRUE(mosaic->record_download(*rec).ok());
  auto stats = rec->submit_and_wait();
  ASSERT_TRUE(stats.ok()) << stats.message();
  ASSERT_EQ(stats->dispatches.size(), 2u);
  if (ctx().snapshot().timestamp_valid_bits > 0) {
    EXPECT_TRUE(stats->has_gpu_times);
    EXPECT_GT(stats->dispatches[0].gpu_ms, 0.0);
    EXPECT_GE(stats->gpu_ms, stats->dispatches[0].gpu_ms);
  }
  const FloorMosaic got = mosaic->read();

  FloorMosaic ref = FloorMosaic::blank(a.grid);
  ref.rgba.assign(ref.rgba.size(), kPoisonRgba);
  ref.last_seen.assign(ref.last_seen.size(), kPoisonStamp);
  ASSERT_TRUE(reference::warp_ground(a.image, a.camera, a.T_world_cam, 1, ref).ok());
  ASSERT_TRUE(reference::warp_ground(b.image, b.camera, b.T_world_cam, 2, ref).ok());
  std::size_t from_a = 0, from_b = 0;
  for (std::size_t cell = 0; cell < got.last_seen.size(); ++cell) {
    from_a += got.last_seen[cell] == 1;
    from_b += got.last_seen[cell] == 2;
  }
  EXPECT_GT(from_a, 0u);
  EXPECT_GT(from_b, 0u);
  // Frame 2 is compared as a normal case; frame-1 cells only where frame 2 did not write them.
  expect_conforms(conformance::compare_warp(b, got, ref, 2, /*check_untouched=*/false),
                  "second dispatch");
  std::size_t stamp_mismatch = 0, stray = 0;
  for (std::size_t cell = 0; cell < got.last_seen.size(); ++cell) {
    if (got.last_seen[cell] != 2 && ref.last_seen[cell] != 2)
      stamp_mismatch += got.last_seen[cell] != ref.last_seen[cell];
    const bool written = got.last_seen[cell] == 1 || got.last_seen[cell] == 2;
    stray += !written && (got.last_seen[cell] != kPoisonStamp || got.rgba[cell] != kPoisonRgba);
  }
  EXPECT_EQ(stray, 0u) << "cells changed without being stamped";
  EXPECT_LE(stamp_mismatch, got.last_seen.size() / 200)
      << "frame-1 stamps differ beyond boundary cells";
}

// The robot's own boxes between the camera and the floor: the cells seen through them keep what
// the mosaic held, on both sides. Exact but for cells whose line of sight grazes a box (the
// kernel's slab test is in float): a cell is excused when moving every face by 0.1 mm changes
// the reference's answer.
TEST_F(WarpConformance, RobotBoxesHideTheFloorBehindThem) {
  test::Prng rng(57);
  for (int k = 0; k < 6; ++k) {
    WarpCase c = draw_case(rng, 160 + rng.below(200), 120 + rng.below(160));
    // Boxes hanging below the camera and ahead of it (legs, feet), and one around the camera
    // itself (the head it is mounted on, which must not hide anything).
    const Eigen::Vector3d cam = c.T_world_cam.translation();
    const Eigen::Vector3d ahead = c.T_world_cam.linear().col(2);
    std::vector<BodyBox> boxes;
    BodyBox head;
    head.T_world_box.translation() = cam;
    head.size = Eigen::Vector3d(0.2, 0.2, 0.2);
    boxes.push_back(head);
    for (int b = 0; b < 6; ++b) {
      BodyBox box;
      const double along = rng.uniform(0.2, 0.9);
      Eigen::Vector3d centre = cam + along * cam.z() * ahead;
      centre.z() = rng.uniform(0.05, 0.6) * cam.z();
      centre.x() += rng.uniform(-0.2, 0.2);
      centre.y() += rng.uniform(-0.2, 0.2);
      box.T_world_box.translation() = centre;
      box.T_world_box.linear() =
          (Eigen::AngleAxisd(rng.uniform(-3.1, 3.1), Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(rng.uniform(-0.4, 0.4), Eigen::Vector3d::UnitY()))
              .toRotationMatrix();
      box.size =
          Eigen::Vector3d(rng.uniform(0.05, 0.3), rng.uniform(0.05, 0.2), rng.uniform(0.05, 0.5));
      boxes.push_back(box);
    }
    const float margin = static_cast<float>(rng.uniform(0, 0.04));
    vk::Context& vc = ctx();
    auto mosaic = kernels::DeviceFloorMosaic::create(vc, c.grid);
    ASSERT_TRUE(mosaic.ok());
    auto kernel = kernels::WarpGroundKernel::create(vc, c.camera, *mosaic);
    ASSERT_TRUE(kernel.ok()) << kernel.message();
    auto rec = vk::FrameRecorder::create(vc);
    ASSERT_TRUE(rec.ok() && rec->begin().ok());
    ASSERT_TRUE(rec->fill(mosaic->rgba(), kPoisonRgba).ok());
    ASSERT_TRUE(rec->fill(mosaic->last_seen(), kPoisonStamp).ok());
    const Status recorded = kernel->record(*rec, c.image, c.T_world_cam, 3, boxes, margin);
    ASSERT_TRUE(recorded.ok()) << recorded.message();
    ASSERT_TRUE(mosaic->record_download(*rec).ok());
    ASSERT_TRUE(rec->submit_and_wait().ok());
    const FloorMosaic kernel_mosaic = mosaic->read();
    FloorMosaic ref = FloorMosaic::blank(c.grid);
    ref.rgba.assign(ref.rgba.size(), kPoisonRgba);
    ref.last_seen.assign(ref.last_seen.size(), kPoisonStamp);
    ASSERT_TRUE(
        reference::warp_ground(c.image, c.camera, c.T_world_cam, 3, ref, boxes, margin).ok());
    FloorMosaic open_view = FloorMosaic::blank(c.grid);
    ASSERT_TRUE(reference::warp_ground(c.image, c.camera, c.T_world_cam, 3, open_view).ok());
    const double fold = fold_radius_sq(c.camera.distortion);
    std::size_t hidden = 0, excused = 0, mismatched = 0;
    for (std::uint32_t j = 0; j < c.grid.height; ++j) {
      for (std::uint32_t i = 0; i < c.grid.width; ++i) {
        const std::size_t cell = c.grid.index(i, j);
        const bool kw = kernel_mosaic.last_seen[cell] == 3, rw = ref.last_seen[cell] == 3;
        hidden += open_view.last_seen[cell] == 3 && !rw;
        if (kw == rw) continue;
        const double x = c.grid.cell_centre_x(i), y = c.grid.cell_centre_y(j);
        const bool grazing =
            line_of_sight_blocked(c.T_world_cam.translation(), x, y, boxes, margin + 1e-4) !=
            line_of_sight_blocked(c.T_world_cam.translation(), x, y, boxes,
                                  std::max(0.0, margin - 1e-4));
        const auto p = reference::project_floor_point(c.camera, c.T_world_cam, x, y, fold);
        (grazing || conformance::near_warp_boundary(c.camera, p, fold) ? excused : mismatched)++;
      }
    }
    std::printf("  %ux%u grid: %zu cells hidden by the boxes, %zu excused, %zu mismatched\n",
                c.grid.width, c.grid.height, hidden, excused, mismatched);
    EXPECT_EQ(mismatched, 0u);
    EXPECT_LE(excused, hidden / 50 + 5);
    if (k == 0) {
      EXPECT_GT(hidden, 0u);
    }
  }
}

TEST_F(WarpConformance, BadFramesAreRefusedAndTheMapIsUntouched) {
  test::Prng rng(test::test_seeds({51}).front());
  const WarpCase c = draw_case(rng, 64, 48);
  auto mosaic = kernels::DeviceFloorMosaic::create(ctx(), c.grid);
  ASSERT_TRUE(mosaic.ok());
  auto kernel = kernels::WarpGroundKernel::create(ctx(), c.camera, *mosaic);
  ASSERT_TRUE(kernel.ok());
  auto rec = vk::FrameRecorder::create(ctx());
  ASSERT_TRUE(rec.ok());
  ASSERT_TRUE(rec->begin().ok());
  ASSERT_TRUE(kernel->record(*rec, c.image, c.T_world_cam, 1).ok());  // a good frame first
  ASSERT_TRUE(mosaic->record_download(*rec).ok());
  ASSERT_TRUE(rec->submit_and_wait().ok());
  const FloorMosaic before = mosaic->read();

  ImageRGB8 wrong_size(c.camera.width + 1, c.camera.height);
  Pose nan_pose = c.T_world_cam;
  nan_pose.translation().x() = NAN;
  Pose below = c.T_world_cam;
  below.translation().z() = -0.5;
  Pose sheared = c.T_world_cam;
  sheared.linear()(0, 1) += 0.3;
  ImageRGB8View truncated(c.camera.width, c.camera.height,
                          std::span(c.image.pixels).first(c.image.pixels.size() - 1));

  ASSERT_TRUE(rec->begin().ok());
  const Status s1 = kernel->record(*rec, wrong_size, c.T_world_cam, 2);
  const Status s2 = kernel->record(*rec, c.image, nan_pose, 2);
  const Status s3 = kernel->record(*rec, c.image, below, 2);
  const Status s4 = kernel->record(*rec, c.image, sheared, 2);
  const Status s5 = kernel->record(*rec, truncated, c.T_world_cam, 2);
  EXPECT_FALSE(s1.ok());
  EXPECT_NE(s1.message().find("calibration"), std::string::npos) << s1.message();
  EXPECT_FALSE(s2.ok());
  EXPECT_FALSE(s3.ok());
  EXPECT_NE(s3.message().find("above the floor"), std::string::npos) << s3.message();
  EXPECT_FALSE(s4.ok());
  EXPECT_FALSE(s5.ok());
  ASSERT_TRUE(mosaic->record_download(*rec).ok());
  auto stats = rec->submit_and_wait();
  ASSERT_TRUE(stats.ok());
  EXPECT_TRUE(stats->dispatches.empty());
  const FloorMosaic after = mosaic->read();
  EXPECT_EQ(before.rgba, after.rgba);
  EXPECT_EQ(before.last_seen, after.last_seen);
}

}  // namespace
}  // namespace stepmap
