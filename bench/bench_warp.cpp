// warp/<variant>/<grid>: the ground-plane warp of a 640x480 RGB8 frame with distortion onto a
// <grid> x <grid> floor grid. items_per_second = floor cells per second.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "stepmap/bench/bench_common.h"
#include "stepmap/bench/warp_scene.h"
#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/kernels/warp_ground.h"
#include "stepmap/reference/warp_ground.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/submit_frame.h"

namespace stepmap::bench {

namespace {

// The warp's arithmetic per cell, counted from shaders/warp_ground.comp for add_roofline_counters
// (one op per instruction: an FMA, a compare, a select each count one): the cell's camera
// coordinates, the perspective division, the distortion with its rational denominator, the pixel
// coordinates and the write masks (about 45), and the bilinear sample (about 135: the pixel
// indices, two three-word fetches and their funnel shifts, four pixels unpacked to floats, three
// lerps per channel, rounding and packing).
constexpr double kWarpOpsPerCell = 180.0;

// The warp's gathers per iteration (a gather: one invocation's texel fetch of an image word at a
// data-dependent index), for add_roofline_counters: each cell it writes samples the image
// bilinearly, 4 fetches with the RGBX8 layout (two aligned words a row) and 6 with RGB8 (three
// words a row; shaders/warp_ground.comp, sample_packed and pixel_pair). The cells written are the
// scene's coverage of the grid. The layout is the kernel's own (choose_warp_image_layout, unless
// the tuning sweep sets it): RGB8 for the 200 and 400 grids (fewer cells than the 640x480 image
// has pixels), RGBX8 for the 1000 grid. An invocation samples all four cells of its quad once one
// of them is written, so at the edge of the view a few more fetches run than are counted.
double warp_gathers(const WarpScene& s, kernels::WarpImageLayout layout) {
  const double fetches_per_cell = layout == kernels::WarpImageLayout::kRgbx8 ? 4.0 : 6.0;
  return fetches_per_cell * s.coverage * static_cast<double>(s.grid.cell_count());
}

// The least a warp moves: the raw image read once, and the mosaic's colour and last-seen words
// (8 bytes a cell) written once.
double warp_bytes_min(const WarpScene& s) {
  return static_cast<double>(s.image.size_bytes()) + 8.0 * static_cast<double>(s.grid.cell_count());
}

FloorMosaic reference_mosaic(const WarpScene& s) {
  FloorMosaic m = FloorMosaic::blank(s.grid);
  (void)reference::warp_ground(s.image, s.camera, s.T_world_cam, 1, m);
  return m;
}

// Fraction of the cells written by both whose colours agree within `tol` per channel.
double agreement(const FloorMosaic& a, const FloorMosaic& b, int tol) {
  std::size_t both = 0, ok = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    if (a.last_seen[i] == kNeverSeen || b.last_seen[i] == kNeverSeen) continue;
    ++both;
    bool same = true;
    for (int c = 0; c < 3; ++c)
      same &= std::abs(channel_of(a.rgba[i], c) - channel_of(b.rgba[i], c)) <= tol;
    ok += same;
  }
  return both ? static_cast<double>(ok) / both : 0.0;
}

void warp_reference(benchmark::State& state, std::uint32_t cells) {
  const WarpScene& s = cached_warp_scene(cells);
  if (!check_warp_scene(state, s)) return;
  FloorMosaic m = FloorMosaic::blank(s.grid);
  std::uint32_t frame = 0;
  for (auto _ : state) {
    const Status st = reference::warp_ground(s.image, s.camera, s.T_world_cam, frame++, m);
    if (!st) state.SkipWithError(st.message().c_str());
    benchmark::DoNotOptimize(m.rgba.data());
  }
  set_cell_throughput(state, s);
  state.SetLabel("CPU reference, 1 thread");
}

void warp_vulkan(benchmark::State& state, std::uint32_t cells,
                 std::optional<kernels::WarpGroundConfig> config) {
  std::string why;
  vk::Context* ctx = vulkan_context(&why);
  if (!ctx) {
    state.SkipWithError(("no Vulkan device: " + why).c_str());
    return;
  }
  const WarpScene& s = cached_warp_scene(cells);
  if (!check_warp_scene(state, s)) return;
  auto mosaic = kernels::DeviceFloorMosaic::create(*ctx, s.grid);
  auto rec = vk::FrameRecorder::create(*ctx);
  if (!mosaic || !rec) {
    state.SkipWithError("device buffers could not be created");
    return;
  }
  auto kernel = kernels::WarpGroundKernel::create(*ctx, s.camera, *mosaic, config);
  if (!kernel) {
    state.SkipWithError(kernel.message().c_str());
    return;
  }
  // Verify (and pay the pipeline's first-dispatch JIT) before timing.
  bool ok = rec->begin().ok() && mosaic->record_clear(*rec).ok() &&
            kernel->record(*rec, s.image, s.T_world_cam, 1).ok() &&
            mosaic->record_download(*rec).ok() && rec->submit_and_wait().ok();
  const double agree = ok ? agreement(mosaic->read(), reference_mosaic(s), 1) : 0.0;
  if (agree < 0.999) {
    state.SkipWithError(
        ("kernel output disagrees with the reference: " + std::to_string(agree)).c_str());
    return;
  }
  double gpu_ms = 0.0;
  std::map<std::string, double> stage_ms;
  std::uint64_t bytes_up = 0;
  std::uint32_t frame = 2;
  for (auto _ : state) {
    auto stats = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
      return kernel->record(f, s.image, s.T_world_cam, frame++);
    });
    if (!stats) {
      state.SkipWithError(stats.message().c_str());
      break;
    }
    gpu_ms += stats->gpu_ms;
    for (const auto& d : stats->dispatches) stage_ms[d.label] += d.gpu_ms;
    bytes_up = stats->bytes_host_to_device;
  }
  set_cell_throughput(state, s);
  state.counters["gpu_ms"] = benchmark::Counter(gpu_ms, benchmark::Counter::kAvgIterations);
  for (const auto& [label, ms] : stage_ms) {
    state.counters["gpu_ms_" + label] = benchmark::Counter(ms, benchmark::Counter::kAvgIterations);
  }
  state.counters["bytes_up"] = static_cast<double>(bytes_up);
  const auto& c = kernel->config();
  add_roofline_counters(state, warp_bytes_min(s),
                        kWarpOpsPerCell * static_cast<double>(s.grid.cell_count()),
                        warp_gathers(s, *c.image_layout));
  state.SetLabel(ctx->device_label() + ", wg " + std::to_string(c.workgroup_x) + "x" +
                 std::to_string(c.workgroup_y));
}

// The chain a user writes for a distorted camera: undistortion maps once, then per frame
// cv::remap (undistort) and cv::warpPerspective onto the grid.
void warp_opencv(benchmark::State& state, std::uint32_t cells) {
  const WarpScene& s = cached_warp_scene(cells);
  if (!check_warp_scene(state, s)) return;
  cv::setNumThreads(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  const OpenCvWarp warp = make_opencv_warp(s);
  const cv::Mat raw(warp.image_size, CV_8UC3, const_cast<std::uint8_t*>(s.image.pixels.data()));
  cv::Mat undistorted, floor;
  auto run = [&] {
    warp.run(raw, undistorted, floor);
  };
  // Verify: OpenCV quantises coordinates to 1/32 px and interpolates twice, so it is a loose
  // cross-check against the reference, not a conformance test.
  run();
  FloorMosaic cv_mosaic = FloorMosaic::blank(s.grid);
  const FloorMosaic ref = reference_mosaic(s);
  for (std::uint32_t j = 0; j < s.grid.height; ++j) {
    for (std::uint32_t i = 0; i < s.grid.width; ++i) {
      const std::size_t cell = s.grid.index(i, j);
      const cv::Vec3b px = floor.at<cv::Vec3b>(static_cast<int>(j), static_cast<int>(i));
      if (px == cv::Vec3b(0, 0, 0)) continue;  // BORDER_CONSTANT: outside the undistorted view
      cv_mosaic.rgba[cell] = pack_rgba(px[0], px[1], px[2]);
      cv_mosaic.last_seen[cell] = 1;
    }
  }
  const double agree = agreement(cv_mosaic, ref, 16);
  if (agree < 0.97) {
    state.SkipWithError(
        ("OpenCV output disagrees with the reference: " + std::to_string(agree)).c_str());
    return;
  }
  state.counters["agree_16"] = agree;
  for (auto _ : state) {
    run();
    benchmark::DoNotOptimize(floor.data);
  }
  set_cell_throughput(state, s);
  state.SetLabel("OpenCV " CV_VERSION ", " + std::to_string(cv::getNumThreads()) + " threads");
}

}  // namespace

void register_warp_benchmarks() {
  for (std::uint32_t cells : {200u, 400u, 1000u}) {
    const std::string n = std::to_string(cells);
    // All variants are timed by wall clock (Google Benchmark appends "/real_time" to the name):
    // the Vulkan variant's work runs on the driver's threads, OpenCV's on its pool.
    benchmark::RegisterBenchmark(("warp/reference/" + n).c_str(), warp_reference, cells)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("warp/vulkan/" + n).c_str(), warp_vulkan, cells, std::nullopt)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("warp/opencv/" + n).c_str(), warp_opencv, cells)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  // Configuration sweep for tuning (STEPMAP_BENCH_TUNE=1): warp_config/<wx>x<wy>/<layout>/<grid>.
  if (const char* tune = std::getenv("STEPMAP_BENCH_TUNE"); tune && *tune == '1') {
    const std::pair<std::uint32_t, std::uint32_t> shapes[] = {{64, 1}, {32, 2}, {16, 4},  {8, 8},
                                                              {4, 16}, {8, 4},  {16, 16}, {8, 32}};
    for (std::uint32_t cells : {400u, 1000u}) {
      for (const auto& [wx, wy] : shapes) {
        for (const auto layout :
             {kernels::WarpImageLayout::kRgb8, kernels::WarpImageLayout::kRgbx8}) {
          const kernels::WarpGroundConfig c{wx, wy, layout};
          const std::string name =
              "warp_config/" + std::to_string(wx) + "x" + std::to_string(wy) +
              (layout == kernels::WarpImageLayout::kRgb8 ? "/rgb8/" : "/rgbx8/") +
              std::to_string(cells);
          benchmark::RegisterBenchmark(name.c_str(), warp_vulkan, cells, std::optional(c))
              ->Unit(benchmark::kMillisecond)
              ->UseRealTime();
        }
      }
    }
  }
}

}  // namespace stepmap::bench
