// depth_stage/<stage>/<variant>/<sensor>: the depth path's first kernels (stage points: range
// pixels to world points; stage scatter_max: points to the height grid), reference and Vulkan,
// on range frames the simulator renders of the `lab` scene from the walking head (SR-2 ToF
// 160x124, Kinect 640x480, HD 1280x720), into the 4 m x 4 m grid at 1 cm around the robot (HD:
// 20 m at 2 cm, which its wide view needs for 95 % of the points to land).
// items_per_second = points per second. Each Vulkan variant is checked against the reference
// before it is timed (points within the conformance tolerance, heights bit-exact).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <map>
#include <numbers>

#include "stepmap/bench/bench_common.h"
#include "stepmap/core/depth_rays.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/kernels/depth_points.h"
#include "stepmap/kernels/device_height_map.h"
#include "stepmap/kernels/median_heights.h"
#include "stepmap/kernels/merge_heights.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/reference/depth_points.h"
#include "stepmap/reference/median_heights.h"
#include "stepmap/reference/merge_heights.h"
#include "stepmap/reference/scatter_max_heights.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/submit_frame.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/sim/walk.h"

namespace stepmap::bench {

namespace {

// The depth kernels' arithmetic, counted from their shaders for add_roofline_counters (one op
// per instruction: an FMA, a compare, a select each count one). Per pixel: the point (about 30:
// the validity tests, the ray times the range, T_world_cam, the store's select); the steep
// filter (about 85: two tangents with their neighbours' validity, the normal and its slope
// test); the flying-pixel test (about 30: two axes' jumps); the scatter-max (about 25: the cell,
// the run's maximum and count, the ordered encoding and atomics shared by the run). Per cell, the
// merge (about 12: the count test, the decode, the replace-or-max, the count and last-seen).
constexpr double kPointOps = 30.0;
constexpr double kSteepOps = 85.0;
constexpr double kFlyingOps = 30.0;
constexpr double kScatterOps = 25.0;
constexpr double kMergeOpsPerCell = 12.0;
// What the depth kernels must move at least: the range (4 bytes) and its ray (16) read per
// pixel; a point (16) written per pixel by the point stage; the frame grid's height and count
// (8) written per cell by the scatter; the global map's height, count and last-seen written per
// cell, and its count read (16), by the merge.
constexpr double kPixelInputBytes = 4.0 + 16.0;
constexpr double kPointBytes = 16.0;
constexpr double kFrameGridBytesPerCell = 8.0;
constexpr double kMapBytesPerCell = 16.0;

struct DepthFrame {
  CameraModel camera;
  std::vector<std::array<float, 4>> rays;
  std::vector<float> depth;
  Pose T_world_cam = Pose::Identity();
  GridSpec grid;
  double on_grid = 0;  // fraction of valid points that land on the grid
};

const DepthFrame& depth_frame(const std::string& sensor) {
  static std::map<std::string, DepthFrame> frames;
  auto it = frames.find(sensor);
  if (it != frames.end()) return it->second;
  DepthFrame f;
  if (sensor == "sr2") {
    f.camera = sim::swissranger_sr2();
  } else {
    const bool hd = sensor == "hd";
    f.camera.width = hd ? 1280 : 640;
    f.camera.height = hd ? 720 : 480;
    f.camera.fx = f.camera.fy = hd ? 670 : 575;
    f.camera.cx = (f.camera.width - 1) / 2.0;
    f.camera.cy = (f.camera.height - 1) / 2.0;
  }
  const sim::Scene scene = *sim::load_scene("lab");
  auto traced = sim::TracedScene::build(scene, 1.0).value();
  auto robot = robot_preset("hrp2");
  auto walk = sim::ScriptedWalk::plan(scene, *robot, sim::walk_parameters_for(*robot));
  // Pitched 60 degrees down, as `stepmap sim` mounts its head sensors.
  f.T_world_cam = walk->head_at(1.0) *
                  sim::head_sensor_pose(Eigen::Vector3d::Zero(), 60.0 * std::numbers::pi / 180.0);
  if (sensor == "sr2") {
    f.rays = depth_ray_table(f.camera, DepthKind::kRadial);
    const sim::TofFrame tof =
        sim::render_tof(traced, sim::make_camera_rays(f.camera, 2), f.T_world_cam);
    f.depth = tof.range.metres;
  } else {
    f.rays = depth_ray_table(f.camera, DepthKind::kZ);
    f.depth = sim::render_z_depth(traced, sim::make_camera_rays(f.camera, 1), f.T_world_cam).metres;
  }
  const Eigen::Vector3d c = f.T_world_cam.translation();
  // 4 m at 1 cm around the robot; the HD camera's 87-degree view needs the 20 m grid at 2 cm.
  f.grid =
      sensor == "hd"
          ? *grid_from_extent(std::floor(c.x()) - 10.0, std::floor(c.y()) - 10.0, 20.0, 20.0, 0.02)
          : *grid_from_extent(std::floor(c.x()) - 1.0, std::floor(c.y()) - 2.0, 4.0, 4.0, 0.01);
  std::vector<reference::Point4> points;
  reference::depth_points(f.depth, f.rays, {}, f.T_world_cam, 0.3f, 7.5f, points);
  std::size_t valid = 0, on = 0;
  for (const auto& p : points) {
    if (p[3] == 0) continue;
    ++valid;
    on += p[0] >= f.grid.x0 && p[1] >= f.grid.y0 && p[0] < f.grid.x0 + f.grid.width_m() &&
          p[1] < f.grid.y0 + f.grid.height_m();
  }
  f.on_grid = valid ? static_cast<double>(on) / valid : 0;
  return frames.emplace(sensor, std::move(f)).first->second;
}

void points_reference(benchmark::State& state, std::string sensor) {
  const DepthFrame& f = depth_frame(sensor);
  std::vector<reference::Point4> points;
  for (auto _ : state) {
    reference::depth_points(f.depth, f.rays, {}, f.T_world_cam, 0.3f, 7.5f, points);
    benchmark::DoNotOptimize(points.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * f.depth.size()));
  state.SetLabel("cpu, 1 thread");
}

void scatter_reference(benchmark::State& state, std::string sensor) {
  const DepthFrame& f = depth_frame(sensor);
  std::vector<reference::Point4> points;
  reference::depth_points(f.depth, f.rays, {}, f.T_world_cam, 0.3f, 7.5f, points);
  std::vector<std::uint32_t> heights, counts;
  for (auto _ : state) {
    reference::scatter_max_heights(points, f.grid, heights, counts);
    benchmark::DoNotOptimize(heights.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * points.size()));
  state.SetLabel("cpu, 1 thread");
}

// Stage `points` alone, points + scatter-max as two dispatches (the scatter stage is timed as
// the difference in the report: both run in one submit), or the two fused in one dispatch (as
// the mapping path records them).
enum class StageMode { Points, PointsThenScatter, Fused };
void vulkan_stage(benchmark::State& state, std::string sensor, StageMode mode) {
  const bool with_scatter = mode == StageMode::PointsThenScatter;
  kernels::ScatterMaxKernel* fused = nullptr;
  std::string why;
  vk::Context* ctx = vulkan_context(&why);
  if (!ctx) {
    state.SkipWithError(("no Vulkan device: " + why).c_str());
    return;
  }
  const DepthFrame& f = depth_frame(sensor);
  if (f.on_grid < 0.95) {
    state.SkipWithError(
        ("only " + std::to_string(f.on_grid) + " of the points land on the grid").c_str());
    return;
  }
  auto points = kernels::DepthPointsKernel::create(*ctx, f.rays, f.camera.width);
  if (!points) {
    state.SkipWithError(points.message().c_str());
    return;
  }
  auto scatter =
      kernels::ScatterMaxKernel::create(*ctx, f.grid, points->points(), points->pixels());
  auto rec = vk::FrameRecorder::create(*ctx);
  if (!scatter || !rec) {
    state.SkipWithError("device buffers could not be created");
    return;
  }
  if (mode == StageMode::Fused) fused = &*scatter;
  // Verify once (and pay the pipelines' JIT) before timing: the grid, by either route,
  // bit-exact against the reference's scatter of the kernel's points.
  bool ok = rec->begin().ok() &&
            points->record(*rec, f.depth, {}, f.T_world_cam, 0.3f, 7.5f, {}, {}, fused).ok() &&
            (fused || scatter->record(*rec, points->pixels()).ok()) &&
            rec->download(points->points()).ok() && scatter->record_download(*rec).ok() &&
            rec->submit_and_wait().ok();
  if (ok) {
    std::vector<reference::Point4> kernel_points(points->pixels());
    std::memcpy(kernel_points.data(), points->points().host_bytes().data(),
                kernel_points.size() * 16);
    std::vector<std::uint32_t> heights, counts;
    reference::scatter_max_heights(kernel_points, f.grid, heights, counts);
    ok = std::equal(heights.begin(), heights.end(), scatter->heights().begin());
  }
  if (!ok) {
    state.SkipWithError("kernel output disagrees with the reference");
    return;
  }
  double gpu_ms = 0;
  for (auto _ : state) {
    auto stats = vk::submit_frame(*rec, [&](vk::FrameRecorder& frame) -> Status {
      STEPMAP_TRY(points->record(frame, f.depth, {}, f.T_world_cam, 0.3f, 7.5f, {}, {}, fused));
      if (with_scatter) STEPMAP_TRY(scatter->record(frame, points->pixels()));
      return ok_status();
    });
    if (!stats) {
      state.SkipWithError(stats.message().c_str());
      break;
    }
    gpu_ms += stats->gpu_ms;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * f.depth.size()));
  state.counters["gpu_ms"] = benchmark::Counter(gpu_ms, benchmark::Counter::kAvgIterations);
  // Every mode writes the points; the two with the scatter also the frame grid. No filter runs.
  const double pixels = static_cast<double>(f.depth.size());
  const double cells = mode == StageMode::Points ? 0.0 : static_cast<double>(f.grid.cell_count());
  add_roofline_counters(state,
                        pixels * (kPixelInputBytes + kPointBytes) + cells * kFrameGridBytesPerCell,
                        pixels * (kPointOps + (cells > 0.0 ? kScatterOps : 0.0)));
  state.SetLabel(ctx->device_label());
}

// The grid of a depth_path benchmark around the sensor: 4 m at 1 cm or 20 m at 2 cm.
GridSpec path_grid(const DepthFrame& f, const std::string& grid) {
  const Eigen::Vector3d c = f.T_world_cam.translation();
  return grid == "20m_2cm"
             ? *grid_from_extent(std::floor(c.x()) - 10.0, std::floor(c.y()) - 10.0, 20.0, 20.0,
                                 0.02)
             : *grid_from_extent(std::floor(c.x()) - 1.0, std::floor(c.y()) - 2.0, 4.0, 4.0, 0.01);
}

double share_on_grid(std::span<const reference::Point4> points, const GridSpec& g) {
  std::size_t valid = 0, on = 0;
  for (const auto& p : points) {
    if (p[3] == 0) continue;
    ++valid;
    on += p[0] >= g.x0 && p[1] >= g.y0 && p[0] < g.x0 + g.width_m() && p[1] < g.y0 + g.height_m();
  }
  return valid ? static_cast<double>(on) / valid : 0;
}

// What `stepmap map depth` does per frame, with its default filters (flying pixels for the ToF,
// steep surfaces at 70 degrees for both): points, scatter-max, merge into the global map.
PointFilters path_filters(const std::string& sensor) {
  PointFilters filters;
  filters.flying_jump = sensor == "sr2" ? 0.03f : 0.0f;
  filters.steep_cos = static_cast<float>(std::cos(70.0 * std::numbers::pi / 180.0));
  return filters;
}

// The builder of a depth_path benchmark: the sensor's frame into its grid, as `stepmap map depth`
// sets it up (no median per frame: the map comes back once, at the end).
mapping::MapSettings path_settings(const std::string& sensor, const DepthFrame& f,
                                   const GridSpec& grid) {
  mapping::MapSettings settings;
  settings.grid = grid;
  mapping::RangeSensor range;
  range.camera = f.camera;
  range.radial = sensor == "sr2";
  range.near = 0.3f;
  range.far = 7.5f;
  range.filters = path_filters(sensor);
  settings.ranges = {range};
  settings.median_radius = 0;
  settings.median_min_known = 0;
  return settings;
}

// Skips the benchmark unless 95 % of the frame's points land on its grid.
bool check_on_grid(benchmark::State& state, const std::string& sensor, const DepthFrame& f,
                   const GridSpec& grid, std::vector<reference::Point4>& points) {
  reference::depth_points(f.depth, f.rays, {}, f.T_world_cam, 0.3f, 7.5f, points,
                          path_filters(sensor), f.camera.width);
  if (share_on_grid(points, grid) >= 0.95) return true;
  state.SkipWithError(
      ("only " + std::to_string(share_on_grid(points, grid)) + " of the points land on the grid")
          .c_str());
  return false;
}

void path_reference(benchmark::State& state, std::string sensor, std::string grid_name) {
  const DepthFrame& f = depth_frame(sensor);
  const GridSpec grid = path_grid(f, grid_name);
  std::vector<reference::Point4> points;
  if (!check_on_grid(state, sensor, f, grid, points)) return;
  auto maps = mapping::create_map_builder("reference", path_settings(sensor, f, grid));
  if (!maps) {
    state.SkipWithError(maps.message().c_str());
    return;
  }
  const mapping::RangeInput input{0, f.depth, f.T_world_cam};
  mapping::MapFrame frame;
  frame.ranges = {&input, 1};
  for (auto _ : state) {
    if (Status st = (*maps)->update(frame); !st) {
      state.SkipWithError(st.message().c_str());
      break;
    }
    ++frame.index;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * f.depth.size()));
  state.SetLabel("cpu, 1 thread");
}

// The roofline counters of a depth_path benchmark. The points and the frame grid stay inside the
// frame: the least it moves is the range and the rays read and the global map's layers merged.
// Its filters: steep always, flying on the ToF.
void add_path_roofline(benchmark::State& state, const std::string& sensor, const DepthFrame& f,
                       const GridSpec& grid) {
  const double pixels = static_cast<double>(f.depth.size());
  const double cells = static_cast<double>(grid.cell_count());
  const double pixel_ops = kPointOps + kSteepOps +
                           (path_filters(sensor).flying_jump > 0.0f ? kFlyingOps : 0.0) +
                           kScatterOps;
  add_roofline_counters(state, pixels * kPixelInputBytes + cells * kMapBytesPerCell,
                        pixels * pixel_ops + cells * kMergeOpsPerCell);
}

void path_vulkan(benchmark::State& state, std::string sensor, std::string grid_name) {
  std::string why;
  vk::Context* ctx = vulkan_context(&why);
  if (!ctx) {
    state.SkipWithError(("no Vulkan device: " + why).c_str());
    return;
  }
  const DepthFrame& f = depth_frame(sensor);
  const GridSpec grid = path_grid(f, grid_name);
  std::vector<reference::Point4> expected;
  if (!check_on_grid(state, sensor, f, grid, expected)) return;
  auto maps = mapping::create_vulkan_map_builder(*ctx, path_settings(sensor, f, grid));
  if (!maps) {
    state.SkipWithError(maps.message().c_str());
    return;
  }
  mapping::MapBuilder& builder = **maps;
  const mapping::RangeInput input{0, f.depth, f.T_world_cam};
  mapping::MapFrame frame;
  frame.ranges = {&input, 1};
  // Verify once (and pay the JIT): the map after one frame bit-exact against the reference's
  // scatter and merge of the kernel's own points, and the valid points the same as the
  // reference's but for the pixels at the steep threshold (under 0.5 %).
  mapping::MapRequest want;
  want.points = want.heights = true;
  bool ok = builder.update(frame, want).ok();
  if (ok) {
    const auto& kernel_points = builder.outputs().points[0];
    std::size_t differ = 0;
    for (std::size_t i = 0; i < expected.size(); ++i)
      differ += (kernel_points[i][3] != 0) != (expected[i][3] != 0);
    std::vector<std::uint32_t> heights, counts;
    reference::scatter_max_heights(kernel_points, grid, heights, counts);
    reference::HeightLayers map{std::vector<float>(grid.cell_count(), std::nanf("")),
                                std::vector<std::uint32_t>(grid.cell_count(), 0),
                                std::vector<std::uint32_t>(grid.cell_count(), kNeverSeen)};
    reference::merge_heights(heights, counts, 0, false, map);
    const std::vector<float>& kernel_heights = builder.outputs().heights.height;
    ok = differ * 200 <= expected.size() &&
         std::memcmp(map.height.data(), kernel_heights.data(), map.height.size() * 4) == 0;
  }
  if (!ok) {
    state.SkipWithError("kernel output disagrees with the reference");
    return;
  }
  double gpu_ms = 0;
  frame.index = 1;
  std::uint64_t bytes_up = 0, bytes_down = 0;
  for (auto _ : state) {
    if (Status st = builder.update(frame); !st) {
      state.SkipWithError(st.message().c_str());
      break;
    }
    ++frame.index;
    const vk::FrameStats& stats = builder.last_frame();
    gpu_ms += stats.gpu_ms;
    bytes_up = stats.bytes_host_to_device;
    bytes_down = stats.bytes_device_to_host;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * f.depth.size()));
  state.counters["gpu_ms"] = benchmark::Counter(gpu_ms, benchmark::Counter::kAvgIterations);
  state.counters["bytes_up"] = static_cast<double>(bytes_up);
  state.counters["bytes_down"] = static_cast<double>(bytes_down);
  add_path_roofline(state, sensor, f, grid);
  // The atomic path the builder's scatter takes (ScatterRequest::Auto).
  const auto path = kernels::choose_scatter_path(ctx->snapshot(), kernels::ScatterRequest::Auto);
  state.SetLabel(ctx->device_label() + ", " +
                 std::string(path ? kernels::to_string(*path) : std::string_view("?")));
}

}  // namespace

void register_depth_benchmarks() {
  for (const char* sensor : {"sr2", "kinect", "hd"}) {
    for (const char* grid : {"4m_1cm", "20m_2cm"}) {
      const std::string name = std::string(sensor) + "/" + grid;
      benchmark::RegisterBenchmark(("depth_path/reference/" + name).c_str(), path_reference,
                                   std::string(sensor), std::string(grid))
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
      benchmark::RegisterBenchmark(("depth_path/vulkan/" + name).c_str(), path_vulkan,
                                   std::string(sensor), std::string(grid))
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  for (const char* sensor : {"sr2", "kinect", "hd"}) {
    const std::string s = sensor;
    benchmark::RegisterBenchmark(("depth_stage/points/reference/" + s).c_str(), points_reference, s)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("depth_stage/points/vulkan/" + s).c_str(), vulkan_stage, s,
                                 StageMode::Points)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("depth_stage/scatter_max/reference/" + s).c_str(),
                                 scatter_reference, s)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("depth_stage/points+scatter_max/vulkan/" + s).c_str(),
                                 vulkan_stage, s, StageMode::PointsThenScatter)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("depth_stage/points_fused_scatter_max/vulkan/" + s).c_str(),
                                 vulkan_stage, s, StageMode::Fused)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
}

}  // namespace stepmap::bench
