#include "stepmap/apps/demo_warp.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <system_error>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/apps/output_folder.h"
#include "stepmap/apps/warp_demo_device.h"
#include "stepmap/apps/warp_demo_scene.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image_io.h"
#include "stepmap/reference/warp_ground.h"
#include "stepmap/sim/floor_scene.h"

namespace stepmap::apps {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The run's figures on stdout: coverage, the true-colour score, the time per frame, the files.
void print_report(const WarpDemoOptions& options, const GridSpec& grid, const FloorMosaic& mosaic,
                  const sim::FloorScene& scene, const WarpDemoDevice* device, double render_ms,
                  double warp_ms, double gpu_ms, std::uint64_t bytes_up) {
  const std::filesystem::path out(options.out_dir);
  const WarpDemoScore score = score_warp_mosaic(mosaic, scene);
  const double seen = 100.0 * mosaic.seen_cells() / grid.cell_count();
  const double match = score.compared ? 100.0 * score.matching / score.compared : 0.0;
  std::printf("stepmap demo (%s backend%s%s)\n", options.backend.c_str(), device ? ", " : "",
              device ? device->device_label().c_str() : "");
  std::printf("  frames            %u\n", options.frames);
  std::printf("  grid              %ux%u cells at %.3f m\n", grid.width, grid.height,
              grid.resolution);
  std::printf("  floor seen        %.1f %% of cells\n", seen);
  std::printf(
      "  true colour       %.2f %% of %zu seen cells >= 2 cm from a colour edge (|d| <= 12)\n",
      match, score.compared);
  std::printf("  render (CPU)      %.1f ms/frame\n", render_ms / options.frames);
  std::printf("  warp              %.2f ms/frame wall", warp_ms / options.frames);
  if (device)
    std::printf(", %.2f ms/frame GPU, %.0f KiB up/frame", gpu_ms / options.frames,
                bytes_up / 1024.0 / options.frames);
  std::printf("\n  wrote             %s, %s\n", (out / "mosaic.png").c_str(),
              (out / "last_camera_frame.png").c_str());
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
  // The output folder first, so an unwritable one fails before any work; it is moved into place
  // only when the mosaic is written (apps/output_folder.h).
  auto folder = OutputFolder::create(options.out_dir);
  if (!folder) {
    spdlog::error("warp-demo: {}", folder.message());
    return kExitUsage;
  }

  const CameraModel camera = warp_demo_camera();
  const sim::FloorScene scene = sim::lab_floor_scene();
  FloorMosaic mosaic = FloorMosaic::blank(*grid);

  std::optional<WarpDemoDevice> device;
  if (options.backend == "vulkan") {
    device.emplace();
    if (Status s = device->open(options.device, options.validate, camera, *grid); !s) {
      spdlog::error("{}", s.message());
      return kExitEnvironment;
    }
    spdlog::info("device: {}", device->device_label());
  }

  spdlog::info("warping {} frames of {}x{} onto {} with the {} backend", options.frames,
               camera.width, camera.height, to_string(*grid), options.backend);
  const bool progress = spdlog::should_log(spdlog::level::info);  // not with --quiet
  double render_ms = 0, warp_ms = 0, gpu_ms = 0;
  std::uint64_t bytes_up = 0;
  ImageRGB8 last_image;
  for (std::uint32_t f = 0; f < options.frames; ++f) {
    const Pose T_world_cam = warp_demo_pose(f, options.frames);
    auto t0 = Clock::now();
    last_image = sim::render_floor_view(scene, camera, T_world_cam, 2);
    render_ms += ms_since(t0);
    t0 = Clock::now();
    Status status;
    if (device) {
      status = device->warp(last_image, T_world_cam, f, f + 1 == options.frames, gpu_ms, bytes_up);
    } else {
      status = reference::warp_ground(last_image, camera, T_world_cam, f, mosaic);
    }
    warp_ms += ms_since(t0);
    if (!status) spdlog::warn("frame {} skipped: {}", f, status.message());
    if (progress) std::fprintf(stderr, "\r[%3u/%3u] frames warped", f + 1, options.frames);
  }
  if (progress) std::fprintf(stderr, "\n");
  if (device) mosaic = device->read();

  Status written = write_png(folder->file("mosaic.png"), mosaic_to_image(mosaic));
  if (written) written = write_png(folder->file("last_camera_frame.png"), last_image);
  if (written) written = folder->commit();
  if (!written) {
    spdlog::error("{}", written.message());
    return kExitEnvironment;
  }
  print_report(options, *grid, mosaic, scene, device ? &*device : nullptr, render_ms, warp_ms,
               gpu_ms, bytes_up);
  return kExitOk;
}

}  // namespace stepmap::apps
