#pragma once
#include <benchmark/benchmark.h>

#include <string>

#include "stepmap/runtime/context.h"

namespace stepmap::bench {

// The process's Vulkan context (no validation: it is timed), or null with the reason.
vk::Context* vulkan_context(std::string* why);
void release_vulkan();

// The device's own limits on the process's Vulkan context, measured once per process on the
// first call (which takes a fraction of a second; later calls return the same numbers), outside
// any benchmark's timed loop:
//  - copy: kernels/device_copy.h moving 64 MiB device memory to device memory, the best of a few
//    runs, counted as bytes read + bytes written per second;
//  - fma: kernels/device_fma.h on 2^18 invocations, its iterations raised until one dispatch takes
//    at least 10 ms, the best of a few runs, in fused multiply-adds per second.
// Each run is timed by GPU timestamps where the queue has them (the device's own rate, without
// the submit), else by the wall time of its submit and wait.
struct DeviceLimits {
  double copy_bytes_per_second = 0.0;
  double fma_per_second = 0.0;
  bool gpu_timed = false;  // timestamps, not wall time
};
// Null when there is no Vulkan device or a measurement failed (the reason goes to stderr once).
const DeviceLimits* device_limits();

// The roofline counters of a Vulkan kernel benchmark, to be added after its timed loop; the
// benchmark must be timed by wall clock (UseRealTime), as every Vulkan benchmark here is, since
// the rates are divided by its real time:
//  - bytes_min: the bytes an iteration must move at least, as the benchmark counts them (its
//    inputs read once, its outputs written once);
//  - flop_per_byte: ops_per_iteration / bytes_min, where an op is one arithmetic instruction of
//    the kernel's work per item (an FMA, a compare, a select: one each), estimated from the
//    shader as each benchmark's comment counts it;
//  - copy_fraction: (bytes_min per second of the benchmark's time) / the device's copy bandwidth;
//  - fma_fraction: (ops per second) / the device's FMA rate.
// flop_per_byte and fma_fraction are left out where ops_per_iteration is 0 (a copy), the two
// fractions where device_limits() is null. The fractions are rate counters over values already
// divided by the limit: plain fractions, though the console prints them with a "/s".
void add_roofline_counters(benchmark::State& state, double bytes_min, double ops_per_iteration);

void register_warp_benchmarks();
void register_planner_benchmarks();
void register_sim_benchmarks();
void register_depth_benchmarks();
void register_camera_benchmarks();
void register_demo_benchmarks();
void register_device_benchmarks();

}  // namespace stepmap::bench
