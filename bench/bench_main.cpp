// stepmap_bench: every kernel as reference, Vulkan and the OpenCV chain a user would write.
// Names are `<family>/<variant>/<size>`, stable across devices; the device is in the label.
// Each variant's output is verified before it is timed.
#include <benchmark/benchmark.h>

#include "stepmap/bench/bench_common.h"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  stepmap::bench::register_warp_benchmarks();
  stepmap::bench::register_planner_benchmarks();
  stepmap::bench::register_sim_benchmarks();
  stepmap::bench::register_depth_benchmarks();
  stepmap::bench::register_camera_benchmarks();
  stepmap::bench::register_demo_benchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  stepmap::bench::release_vulkan();
  return 0;
}
