// stepmap_bench: every kernel as reference, Vulkan and the OpenCV chain a user would write, and
// the device's own limits (device/*) that the Vulkan benchmarks' roofline counters compare with.
// Names are `<family>/<variant>/<size>`, stable across devices; the device is in the label and
// in the run's context (device, device_type, driver, vulkan_api, lp_num_threads on a CPU device,
// cpu). Each variant's output is verified before it is timed.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "stepmap/bench/bench_common.h"

namespace {

// The CPU's model name from /proc/cpuinfo, or "unknown".
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) break;
    const auto first = line.find_first_not_of(" \t", colon + 1);
    return first == std::string::npos ? "unknown" : line.substr(first);
  }
  return "unknown";
}

// Lavapipe's thread count, fixed before any Vulkan context exists so that results are
// reproducible: LP_NUM_THREADS as the caller set it, otherwise the number of online cores.
std::string fix_lavapipe_threads() {
  if (const char* given = std::getenv("LP_NUM_THREADS"); given && *given) return given;
  const long cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
  const std::string value = std::to_string(cores);
  setenv("LP_NUM_THREADS", value.c_str(), 1);
  return value;
}

// The device every result ran on, in the run's context and as one line on stderr.
void add_device_context(const std::string& lp_threads) {
  using benchmark::AddCustomContext;
  AddCustomContext("cpu", cpu_model());
  std::string why;
  const stepmap::vk::Context* ctx = stepmap::bench::vulkan_context(&why);
  if (!ctx) {
    AddCustomContext("device", "none");
    std::fprintf(stderr, "stepmap_bench: no Vulkan device (%s)\n", why.c_str());
    return;
  }
  const stepmap::vk::DeviceSnapshot& d = ctx->snapshot();
  AddCustomContext("device", d.name);
  AddCustomContext("device_type", std::string(stepmap::vk::to_string(d.type)));
  AddCustomContext("driver",
                   d.driver_info.empty() ? d.driver_name : d.driver_name + " " + d.driver_info);
  AddCustomContext("driver_version", std::to_string(d.driver_version));
  AddCustomContext("vulkan_api", stepmap::vk::api_version_string(d.api_version));
  // The limits every roofline fraction of this run is of (measured once, here, before any
  // benchmark runs).
  if (const stepmap::bench::DeviceLimits* limits = stepmap::bench::device_limits()) {
    AddCustomContext("copy_limit_bytes_per_second", std::to_string(limits->copy_bytes_per_second));
    AddCustomContext("fma_limit_per_second", std::to_string(limits->fma_per_second));
    AddCustomContext("gather_limit_per_second", std::to_string(limits->gather_per_second));
  }
  // LP_NUM_THREADS matters to a CPU device (lavapipe) only.
  const bool cpu_device = d.type == stepmap::vk::DeviceType::Cpu;
  if (cpu_device) AddCustomContext("lp_num_threads", lp_threads);
  const std::string threads = cpu_device ? ", LP_NUM_THREADS=" + lp_threads : "";
  std::fprintf(stderr, "stepmap_bench: device %s%s\n", ctx->device_label().c_str(),
               threads.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const std::string lp_threads = fix_lavapipe_threads();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  add_device_context(lp_threads);
  stepmap::bench::register_warp_benchmarks();
  stepmap::bench::register_planner_benchmarks();
  stepmap::bench::register_sim_benchmarks();
  stepmap::bench::register_depth_benchmarks();
  stepmap::bench::register_camera_benchmarks();
  stepmap::bench::register_demo_benchmarks();
  stepmap::bench::register_device_benchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  stepmap::bench::release_vulkan();
  return 0;
}
