// demo/step/<backend>: one step of `stepmap demo`'s closed loop (render the head camera and the
// depth sensor, localize from mocap and the encoders, update both maps, replan, step), on the
// embedded lab-dynamic scene with seed 1. Each iteration runs the loop for 8 steps (its set-up,
// the device, the kernels and the planner's tables, is left out); the time is the mean step. The
// counters are each stage's share of it, in per cent: render (the simulator, not part of a
// robot's loop), localize, maps (both paths, with readback), plan.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "stepmap/apps/demo.h"
#include "stepmap/apps/exit_codes.h"
#include "stepmap/bench/bench_common.h"

namespace stepmap::bench {

namespace {

void demo_step(benchmark::State& state, std::string backend) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("stepmap_bench_demo_" + backend);
  apps::DemoOptions o;
  o.backend = backend;
  o.steps = 8;
  o.video = false;
  o.quiet = true;
  o.expansions = 60000;  // the same plans on every run
  o.out = out.string();
  nlohmann::json ms;
  for (auto _ : state) {
    const int code = apps::run_demo(o);
    if (code != apps::kExitOk && code != apps::kExitNotMet) {  // not met: the step limit
      state.SkipWithError("the demo failed (no Vulkan device?)");
      return;
    }
    std::ifstream in(out / "footsteps.json");
    ms = nlohmann::json::parse(in)["ms_per_step"];
    state.SetIterationTime(ms["total"].get<double>() / 1000.0);
  }
  const double total = ms["total"].get<double>();
  for (const char* stage : {"render", "localize", "device", "plan"}) {
    state.counters[std::string(stage == std::string("device") ? "maps" : stage) + "_pct"] =
        100.0 * ms[stage].get<double>() / total;
  }
  fs::remove_all(out);
}

}  // namespace

void register_demo_benchmarks() {
  for (const char* backend : {"vulkan", "reference"}) {
    benchmark::RegisterBenchmark((std::string("demo/step/") + backend).c_str(), demo_step, backend)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime()
        ->Iterations(3);
  }
}

}  // namespace stepmap::bench
