// sim/<sensor>/<size>: the synthetic sensors on the `lab` scene from the walking head's pose,
// on sim::simulation_threads() threads (STEPMAP_SIM_THREADS=1 for one core), in rays per second
// (items_per_second) and per core (the `rays_per_core` counter). sim/trace/{packet16,single}: the
// same camera rays traced by rtcIntersect16 (4x4 tiles) and rtcIntersect1 on one thread, the ratio
// the packets are chosen for.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <thread>

#include "stepmap/bench/bench_common.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/sim/tracer.h"
#include "stepmap/sim/walk.h"

namespace stepmap::bench {

namespace {

struct SimSetup {
  sim::Scene scene;
  std::optional<sim::TracedScene> traced;
  Pose T_world_sensor = Pose::Identity();
};

SimSetup* lab_setup() {
  static SimSetup* setup = [] {
    auto* s = new SimSetup;
    s->scene = *sim::load_scene("lab");
    s->traced.emplace(sim::TracedScene::build(s->scene, 1.0).value());
    auto robot = robot_preset("hrp2");
    auto walk = sim::ScriptedWalk::plan(s->scene, *robot, sim::walk_parameters_for(*robot));
    // A head camera 35 degrees down from the head's x axis (`stepmap sim` now mounts its
    // sensors at 60 degrees; the figures in docs/PERFORMANCE.md were taken at 35).
    s->T_world_sensor = walk->head_at(1.0) * sim::head_sensor_pose(Eigen::Vector3d::Zero(),
                                                                   35.0 * std::numbers::pi / 180.0);
    return s;
  }();
  return setup;
}

CameraModel pinhole(std::uint32_t w, std::uint32_t h, double f) {
  CameraModel c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = f;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  return c;
}

void set_rates(benchmark::State& state, std::size_t rays_per_iteration) {
  const double cores = sim::simulation_threads();
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * rays_per_iteration));
  state.counters["rays_per_core"] =
      benchmark::Counter(static_cast<double>(state.iterations() * rays_per_iteration) / cores,
                         benchmark::Counter::kIsRate);
  state.SetLabel("embree3, " + std::to_string(static_cast<int>(cores)) + " threads");
}

void depth_bench(benchmark::State& state, std::uint32_t w, std::uint32_t h) {
  SimSetup* s = lab_setup();
  const sim::CameraRays rays = sim::make_camera_rays(pinhole(w, h, 0.9 * w), 1);
  const DepthImage check = sim::render_z_depth(*s->traced, rays, s->T_world_sensor);
  std::size_t valid = 0;
  for (float d : check.metres) valid += std::isfinite(d) ? 1 : 0;
  if (valid < check.metres.size() / 2) state.SkipWithError("depth frame mostly empty: wrong pose");
  for (auto _ : state) {
    DepthImage z = sim::render_z_depth(*s->traced, rays, s->T_world_sensor);
    benchmark::DoNotOptimize(z.metres.data());
  }
  set_rates(state, std::size_t{w} * h);
}

void colour_bench(benchmark::State& state) {
  SimSetup* s = lab_setup();
  CameraModel camera = pinhole(640, 480, 520);
  camera.distortion.k1 = -0.28;
  camera.distortion.k2 = 0.09;
  const sim::CameraRays rays = sim::make_camera_rays(camera, 1);
  for (auto _ : state) {
    ImageRGB8 image = sim::render_colour(*s->traced, rays, s->T_world_sensor);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  set_rates(state, 640 * 480);
}

void tof_bench(benchmark::State& state) {
  SimSetup* s = lab_setup();
  const sim::CameraRays rays = sim::make_camera_rays(sim::swissranger_sr2(), 2);
  for (auto _ : state) {
    sim::TofFrame f = sim::render_tof(*s->traced, rays, s->T_world_sensor);
    benchmark::DoNotOptimize(f.range.metres.data());
  }
  set_rates(state, 160 * 124 * 4);
}

void trace_bench(benchmark::State& state, bool packets) {
  SimSetup* s = lab_setup();
  const sim::CameraRays camera = sim::make_camera_rays(pinhole(640, 480, 576), 1);
  std::vector<sim::Ray> rays(camera.normal.size());
  const Eigen::Matrix3f R = s->T_world_sensor.linear().cast<float>();
  const Eigen::Vector3f o = s->T_world_sensor.translation().cast<float>();
  for (std::size_t i = 0; i < rays.size(); ++i) {
    rays[i] = {o, R * Eigen::Vector3f(camera.normal[i].x(), camera.normal[i].y(), 1.0f), 1e30f};
  }
  std::vector<sim::Hit> hits(rays.size()), check(rays.size());
  // Both paths must see the same scene (t may differ in the last bits, objects must not, except
  // on the odd ray that grazes an edge).
  s->traced->trace_image(rays, hits, 640);
  s->traced->trace_single(rays, check);
  std::size_t disagree = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) disagree += hits[i].object != check[i].object;
  if (disagree > rays.size() / 1000) state.SkipWithError("packet and single-ray traces disagree");
  for (auto _ : state) {
    if (packets) {
      s->traced->trace_image(rays, hits, 640);
    } else {
      s->traced->trace_single(rays, hits);
    }
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * rays.size()));
  state.SetLabel("embree3, 1 thread");
}

}  // namespace

void register_sim_benchmarks() {
  benchmark::RegisterBenchmark("sim/depth/640x480", depth_bench, 640u, 480u)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("sim/depth/1280x720", depth_bench, 1280u, 720u)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("sim/colour/640x480", colour_bench)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("sim/tof/160x124", tof_bench)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("sim/trace/packet16", trace_bench, true)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("sim/trace/single", trace_bench, false)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

}  // namespace stepmap::bench
