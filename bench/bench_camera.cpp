// camera_path/<variant>/<grid>: the whole per-frame camera path on a 640x480 distorted head-camera
// frame of the lab floor (bench/warp_scene.h, >= 90 % of the grid seen): the undistort + warp into
// the mosaic, YUV segmentation against the floor's patch colours, the 3x3 opening, the occupancy
// grid and the connected components with their moments. items_per_second = floor cells per
// second.
//  - reference: the scalar oracles through the reference MapBuilder, one thread; the packed mask
//    comes back and is labelled by runs, as for vulkan;
//  - vulkan: warp, segmentation, opening and occupancy in one submit; the mask and the occupancy
//    grid come back and the labelling runs on the CPU (docs/kernels.md says why);
//  - opencv: the chain a user writes (remap, warpPerspective, cvtColor, inRange per class,
//    erode/dilate, connectedComponentsWithStats) on all cores.
// Each variant's obstacle mask is checked against the reference's before timing.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "stepmap/bench/bench_common.h"
#include "stepmap/bench/warp_scene.h"
#include "stepmap/core/blobs.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/kernels/warp_ground.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/sim/floor_scene.h"

namespace stepmap::bench {

namespace {

constexpr std::uint32_t kOpen = 3;

// The camera path's arithmetic per cell, counted from its shaders for add_roofline_counters (one
// op per instruction: an FMA, a compare, a select each count one): the warp (about 180,
// bench_warp.cpp), its colour classes (about 35: YUV in fixed point, two table fetches, the
// first class), the segmentation's packing (about 4) and the opening with the occupancy bytes
// (about 10, on words of 32 cells).
constexpr double kCameraOpsPerCell = 230.0;

// The camera path's texel fetches at data-dependent indices (gathers) per iteration, for
// add_roofline_counters: those of its warp stage, per cell written (the scene's coverage of the
// grid), 4 image fetches with the RGBX8 layout or 6 with RGB8 (bench_warp.cpp, warp_gathers), and
// the two class-table fetches of its colour classes (Y, then U and V together). The layout is
// the warp kernel's own choice, choose_warp_image_layout: RGB8 for the 400 grid (fewer cells than
// the 640x480 image has pixels), RGBX8 for the 1000 grid. The segmentation's fetches of the class
// layer, at consecutive indices, are not counted.
double camera_gathers(const WarpScene& s) {
  const bool rgbx = kernels::choose_warp_image_layout(s.camera.width, s.camera.height, s.grid) ==
                    kernels::WarpImageLayout::kRgbx8;
  const double fetches_per_cell = (rgbx ? 4.0 : 6.0) + 2.0;
  return fetches_per_cell * s.coverage * static_cast<double>(s.grid.cell_count());
}

// One class per patch colour of the lab floor: its YUV +- 12 levels.
std::vector<ColourClass> patch_classes() {
  std::vector<ColourClass> classes;
  for (const sim::FloorPatch& p : sim::lab_floor_scene().patches) {
    const Yuv c = rgb_to_yuv(p.colour[0], p.colour[1], p.colour[2]);
    bool known = false;
    for (const ColourClass& k : classes) known = known || k.contains(c);
    if (known || classes.size() == kMaxColourClasses) continue;
    ColourClass cls;
    cls.name = "patch" + std::to_string(classes.size());
    const std::uint8_t v[3] = {c.y, c.u, c.v};
    for (std::size_t ch = 0; ch < 3; ++ch) {
      cls.lo[ch] = static_cast<std::uint8_t>(std::max(0, v[ch] - 12));
      cls.hi[ch] = static_cast<std::uint8_t>(std::min(255, v[ch] + 12));
    }
    classes.push_back(cls);
  }
  return classes;
}

// The camera path's settings for a scene, as the commands make them.
mapping::MapSettings camera_settings(const WarpScene& s) {
  mapping::MapSettings settings;
  settings.grid = s.grid;
  settings.classes = patch_classes();
  settings.cameras = {mapping::CameraSensor{s.camera}};
  settings.open_x = settings.open_y = kOpen;
  return settings;
}

// The scalar references' obstacle mask for one frame, through the reference MapBuilder: the
// oracle the device's and OpenCV's masks are checked against.
Result<std::vector<std::uint32_t>> reference_mask(const WarpScene& s) {
  auto maps = mapping::create_reference_map_builder(camera_settings(s));
  if (!maps) return maps.error();
  const mapping::CameraInput input{0, s.image, s.T_world_cam};
  mapping::MapFrame frame;
  frame.index = 1;
  frame.images = {&input, 1};
  mapping::MapRequest want;
  want.obstacles = true;
  STEPMAP_TRY((*maps)->update(frame, want));
  return mapping::obstacle_cells((*maps)->outputs().obstacle_words, s.grid);
}

double mask_agreement(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  std::size_t same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += (a[i] != 0) == (b[i] != 0);
  return a.empty() ? 0.0 : static_cast<double>(same) / a.size();
}

// One frame through the builder, then its blobs labelled from the packed mask as the device holds
// it: runs, not cells.
Status map_and_label(mapping::MapBuilder& builder, mapping::MapFrame& frame,
                     const mapping::MapRequest& want, const GridSpec& grid, std::uint32_t& blobs) {
  STEPMAP_TRY(builder.update(frame, want));
  ++frame.index;
  const auto runs =
      label_packed_runs(builder.outputs().obstacle_words, grid.width, grid.height, blobs);
  benchmark::DoNotOptimize(blob_moments(runs, blobs, grid).data());
  return ok_status();
}

void camera_reference(benchmark::State& state, std::uint32_t cells) {
  const WarpScene& s = cached_warp_scene(cells);
  if (!check_warp_scene(state, s)) return;
  auto maps = mapping::create_reference_map_builder(camera_settings(s));
  if (!maps) {
    state.SkipWithError(maps.message().c_str());
    return;
  }
  mapping::MapBuilder& builder = **maps;
  mapping::MapRequest want;
  want.obstacles = true;
  const mapping::CameraInput input{0, s.image, s.T_world_cam};
  mapping::MapFrame frame;
  frame.images = {&input, 1};
  std::uint32_t blobs = 0;
  for (auto _ : state) {
    if (Status st = map_and_label(builder, frame, want, s.grid, blobs); !st) {
      state.SkipWithError(st.message().c_str());
      break;
    }
  }
  state.counters["blobs"] = blobs;
  set_cell_throughput(state, s);
  state.SetLabel("CPU reference, 1 thread");
}

void camera_vulkan(benchmark::State& state, std::uint32_t cells) {
  std::string why;
  vk::Context* ctx = vulkan_context(&why);
  if (!ctx) {
    state.SkipWithError(("no Vulkan device: " + why).c_str());
    return;
  }
  const WarpScene& s = cached_warp_scene(cells);
  if (!check_warp_scene(state, s)) return;
  auto maps = mapping::create_vulkan_map_builder(*ctx, camera_settings(s));
  if (!maps) {
    state.SkipWithError(maps.message().c_str());
    return;
  }
  mapping::MapBuilder& builder = **maps;
  // The packed obstacle mask comes back each frame (with the occupancy grid, which the
  // segmentation downloads with it), for the blobs.
  mapping::MapRequest want;
  want.obstacles = true;
  const mapping::CameraInput input{0, s.image, s.T_world_cam};
  mapping::MapFrame frame;
  frame.images = {&input, 1};
  // Verify (and pay the JIT): the mask against the reference's (the warp's colours may differ
  // by one level, which moves a few boundary cells).
  frame.index = 1;
  const bool ok = builder.update(frame, want).ok();
  const auto ref = reference_mask(s);
  const double agree =
      ok && ref
          ? mask_agreement(mapping::obstacle_cells(builder.outputs().obstacle_words, s.grid), *ref)
          : 0.0;
  if (agree < 0.999) {
    state.SkipWithError(
        ("kernel mask disagrees with the reference: " + std::to_string(agree)).c_str());
    return;
  }
  std::uint32_t blobs = 0;
  frame.index = 2;
  double gpu_ms = 0;
  std::uint64_t up = 0, down = 0;
  std::map<std::string, double> stage_ms;
  for (auto _ : state) {
    if (Status st = map_and_label(builder, frame, want, s.grid, blobs); !st) {
      state.SkipWithError(st.message().c_str());
      break;
    }
    const vk::FrameStats& stats = builder.last_frame();
    gpu_ms += stats.gpu_ms;
    for (const auto& d : stats.dispatches) stage_ms[d.label] += d.gpu_ms;
    up = stats.bytes_host_to_device;
    down = stats.bytes_device_to_host;
  }
  state.counters["blobs"] = blobs;
  state.counters["gpu_ms"] = benchmark::Counter(gpu_ms, benchmark::Counter::kAvgIterations);
  for (const auto& [label, ms] : stage_ms) {
    state.counters["gpu_ms_" + label] = benchmark::Counter(ms, benchmark::Counter::kAvgIterations);
  }
  state.counters["bytes_up"] = static_cast<double>(up);
  state.counters["bytes_down"] = static_cast<double>(down);
  // The least the path moves: the raw image read once; what the frame leaves on the device
  // written once (the mosaic's colour, last-seen and class layers: 9 bytes a cell); and what
  // comes back (the occupancy grid, a byte a cell, and the opened mask, a bit a cell).
  const double grid_cells = static_cast<double>(s.grid.cell_count());
  add_roofline_counters(
      state, static_cast<double>(s.image.size_bytes()) + grid_cells * (9.0 + 1.0 + 1.0 / 8),
      kCameraOpsPerCell * grid_cells, camera_gathers(s));
  set_cell_throughput(state, s);
  state.SetLabel(ctx->device_label());
}

void camera_opencv(benchmark::State& state, std::uint32_t cells) {
  const WarpScene& s = cached_warp_scene(cells);
  if (!check_warp_scene(state, s)) return;
  cv::setNumThreads(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  const auto classes = patch_classes();
  const OpenCvWarp warp = make_opencv_warp(s);
  const cv::Mat raw(warp.image_size, CV_8UC3, const_cast<std::uint8_t*>(s.image.pixels.data()));
  const cv::Mat element = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(kOpen, kOpen));
  const cv::Size grid_size = warp.grid_size;
  cv::Mat undistorted, floor, yuv, in_class, mask, eroded, opened, labels, stats, centroids;
  int blobs = 0;
  auto run = [&] {
    warp.run(raw, undistorted, floor);
    cv::cvtColor(floor, yuv, cv::COLOR_RGB2YUV);
    mask = cv::Mat::zeros(grid_size, CV_8UC1);
    for (const ColourClass& c : classes) {
      cv::inRange(yuv, cv::Scalar(c.lo[0], c.lo[1], c.lo[2]), cv::Scalar(c.hi[0], c.hi[1], c.hi[2]),
                  in_class);
      mask |= in_class;
    }
    cv::erode(mask, eroded, element);
    cv::dilate(eroded, opened, element);
    blobs = cv::connectedComponentsWithStats(opened, labels, stats, centroids, 8, CV_32S) - 1;
  };
  run();
  const auto ref = reference_mask(s);
  std::vector<std::uint32_t> cv_mask(s.grid.cell_count());
  for (std::size_t i = 0; i < cv_mask.size(); ++i) cv_mask[i] = opened.data[i] != 0;
  const double agree = ref ? mask_agreement(cv_mask, *ref) : 0.0;
  if (agree < 0.99) {
    state.SkipWithError(
        ("OpenCV mask disagrees with the reference: " + std::to_string(agree)).c_str());
    return;
  }
  state.counters["agree"] = agree;
  for (auto _ : state) {
    run();
    benchmark::DoNotOptimize(stats.data);
  }
  state.counters["blobs"] = blobs;
  set_cell_throughput(state, s);
  state.SetLabel("OpenCV " CV_VERSION ", " + std::to_string(cv::getNumThreads()) + " threads");
}

}  // namespace

void register_camera_benchmarks() {
  for (std::uint32_t cells : {400u, 1000u}) {
    const std::string n = std::to_string(cells);
    benchmark::RegisterBenchmark(("camera_path/reference/" + n).c_str(), camera_reference, cells)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("camera_path/vulkan/" + n).c_str(), camera_vulkan, cells)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("camera_path/opencv/" + n).c_str(), camera_opencv, cells)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
}

}  // namespace stepmap::bench
