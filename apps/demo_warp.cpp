#include "apps/demo_warp.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "apps/exit_codes.h"
#include "core/camera.h"
#include "core/floor_mosaic.h"
#include "core/grid_spec.h"
#include "core/image_io.h"
#include "kernels/device_floor_mosaic.h"
#include "kernels/warp_ground.h"
#include "reference/warp_ground.h"
#include "runtime/context.h"
#include "runtime/frame.h"
#include "sim/floor_scene.h"

namespace stepmap::apps {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// A wide-angle head camera with visible barrel distortion, as on the HRP-2's head.
CameraModel demo_camera() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = 480.0;
  c.fy = 480.0;
  c.cx = 322.5;
  c.cy = 236.0;
  c.distortion = {-0.30, 0.11, 0.0008, -0.0005, -0.018, 0, 0, 0};
  return c;
}

// The head camera of a robot walking from (-1.4, -1.3) to (1.3, 1.2): 1.45 m high with a few
// centimetres of lateral sway and vertical bob at the step frequency, looking 1.3 m ahead.
Pose demo_pose(std::uint32_t frame, std::uint32_t frames) {
  const double s = frames > 1 ? static_cast<double>(frame) / (frames - 1) : 0.0;
  const Eigen::Vector2d start(-1.4, -1.3), goal(1.3, 1.2);
  const Eigen::Vector2d dir = (goal - start).normalized();
  const Eigen::Vector2d side(-dir.y(), dir.x());
  const double phase = s * 6.0 * M_PI;  // three strides
  const Eigen::Vector2d xy = start + s * (goal - start) + 0.03 * std::sin(phase) * side;
  const double z = 1.45 + 0.015 * std::cos(2.0 * phase);
  const Eigen::Vector2d look = xy + 1.3 * dir + 0.2 * std::sin(phase * 0.5) * side;
  return look_at(Eigen::Vector3d(xy.x(), xy.y(), z), Eigen::Vector3d(look.x(), look.y(), 0.0))
      .value();
}

struct Score {
  std::size_t compared = 0;
  std::size_t matching = 0;
};

// Seen cells at least 2 cm from any colour edge must show the floor's true colour.
Score score_against_truth(const FloorMosaic& mosaic, const sim::FloorScene& scene) {
  Score s;
  const GridSpec& g = mosaic.grid;
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const std::size_t cell = g.index(i, j);
      if (mosaic.last_seen[cell] == kNeverSeen) continue;
      const double X = g.cell_centre_x(i), Y = g.cell_centre_y(j);
      if (sim::distance_to_colour_edge(scene, X, Y) < 0.02) continue;
      const sim::Rgb truth = sim::floor_colour(scene, X, Y);
      bool ok = true;
      for (int c = 0; c < 3; ++c) ok &= std::abs(channel_of(mosaic.rgba[cell], c) - truth[c]) <= 12;
      ++s.compared;
      s.matching += ok ? 1 : 0;
    }
  }
  return s;
}

}  // namespace

int run_warp_demo(const WarpDemoOptions& options) {
  auto grid = parse_grid(options.grid);
  if (!grid) {
    spdlog::error("{}", grid.message());
    return kExitUsage;
  }
  if (options.backend != "vulkan" && options.backend != "reference") {
    spdlog::error("--backend must be 'vulkan' or 'reference', got '{}'", options.backend);
    return kExitUsage;
  }
  if (options.frames == 0) {
    spdlog::error("--frames must be at least 1");
    return kExitUsage;
  }
  // Refuse an unwritable output folder before any work starts.
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  const std::filesystem::path probe =
      std::filesystem::path(options.out_dir) / ".stepmap-write-test";
  if (ec || !std::ofstream(probe)) {
    spdlog::error("output folder '{}' cannot be created or written", options.out_dir);
    return kExitUsage;
  }
  std::filesystem::remove(probe, ec);

  const CameraModel camera = demo_camera();
  const sim::FloorScene scene = sim::lab_floor_scene();
  FloorMosaic mosaic = FloorMosaic::blank(*grid);

  std::optional<vk::Context> ctx;
  std::optional<kernels::DeviceFloorMosaic> device_mosaic;
  std::optional<kernels::WarpGroundKernel> kernel;
  std::optional<vk::FrameRecorder> recorder;
  if (options.backend == "vulkan") {
    vk::ContextOptions copts;
    copts.device_selector = options.device;
    copts.validation = options.validate ? vk::Validation::Required : vk::Validation::Off;
    auto c = vk::Context::create(copts);
    if (!c) {
      spdlog::error("{}", c.message());
      return kExitEnvironment;
    }
    ctx.emplace(std::move(c.value()));
    auto m = kernels::DeviceFloorMosaic::create(*ctx, *grid);
    auto r = vk::FrameRecorder::create(*ctx);
    if (!m || !r) {
      spdlog::error("{}", !m ? m.message() : r.message());
      return kExitEnvironment;
    }
    device_mosaic.emplace(std::move(m.value()));
    recorder.emplace(std::move(r.value()));
    auto k = kernels::WarpGroundKernel::create(*ctx, camera, *device_mosaic);
    if (!k) {
      spdlog::error("{}", k.message());
      return kExitEnvironment;
    }
    kernel.emplace(std::move(k.value()));
    Status s = recorder->begin();
    if (s) s = device_mosaic->record_clear(*recorder);
    if (s)
      s = recorder->submit_and_wait().ok() ? ok_status() : make_error("clearing the mosaic failed");
    if (!s) {
      spdlog::error("{}", s.message());
      return kExitEnvironment;
    }
    spdlog::info("device: {}", ctx->device_label());
  }

  spdlog::info("warping {} frames of {}x{} onto {} with the {} backend", options.frames,
               camera.width, camera.height, to_string(*grid), options.backend);
  const bool progress = spdlog::should_log(spdlog::level::info);  // not with --quiet
  double render_ms = 0, warp_ms = 0, gpu_ms = 0;
  std::uint64_t bytes_up = 0;
  ImageRGB8 last_image;
  for (std::uint32_t f = 0; f < options.frames; ++f) {
    const Pose T_world_cam = demo_pose(f, options.frames);
    auto t0 = Clock::now();
    last_image = sim::render_floor_view(scene, camera, T_world_cam, 2);
    render_ms += ms_since(t0);
    t0 = Clock::now();
    Status status;
    if (kernel) {
      status = recorder->begin();
      if (status) status = kernel->record(*recorder, last_image, T_world_cam, f);
      if (status && f + 1 == options.frames) status = device_mosaic->record_download(*recorder);
      if (status) {
        auto stats = recorder->submit_and_wait();
        if (!stats) {
          status = stats.error();
        } else {
          gpu_ms += stats->gpu_ms;
          bytes_up += stats->bytes_host_to_device;
        }
      } else {
        recorder->discard();  // none of the refused frame runs
      }
    } else {
      status = reference::warp_ground(last_image, camera, T_world_cam, f, mosaic);
    }
    warp_ms += ms_since(t0);
    if (!status) spdlog::warn("frame {} skipped: {}", f, status.message());
    if (progress) std::fprintf(stderr, "\r[%3u/%3u] frames warped", f + 1, options.frames);
  }
  if (progress) std::fprintf(stderr, "\n");
  if (device_mosaic) mosaic = device_mosaic->read();

  const std::filesystem::path out(options.out_dir);
  Status written = write_png((out / "mosaic.png").string(), mosaic_to_image(mosaic));
  if (written) written = write_png((out / "last_camera_frame.png").string(), last_image);
  if (!written) {
    spdlog::error("{}", written.message());
    return kExitEnvironment;
  }
  const Score score = score_against_truth(mosaic, scene);
  const double seen = 100.0 * mosaic.seen_cells() / grid->cell_count();
  const double match = score.compared ? 100.0 * score.matching / score.compared : 0.0;
  std::printf("stepmap demo (%s backend%s%s)\n", options.backend.c_str(), ctx ? ", " : "",
              ctx ? ctx->device_label().c_str() : "");
  std::printf("  frames            %u\n", options.frames);
  std::printf("  grid              %ux%u cells at %.3f m\n", grid->width, grid->height,
              grid->resolution);
  std::printf("  floor seen        %.1f %% of cells\n", seen);
  std::printf(
      "  true colour       %.2f %% of %zu seen cells >= 2 cm from a colour edge (|d| <= 12)\n",
      match, score.compared);
  std::printf("  render (CPU)      %.1f ms/frame\n", render_ms / options.frames);
  std::printf("  warp              %.2f ms/frame wall", warp_ms / options.frames);
  if (ctx)
    std::printf(", %.2f ms/frame GPU, %.0f KiB up/frame", gpu_ms / options.frames,
                bytes_up / 1024.0 / options.frames);
  std::printf("\n  wrote             %s, %s\n", (out / "mosaic.png").c_str(),
              (out / "last_camera_frame.png").c_str());
  return kExitOk;
}

}  // namespace stepmap::apps
