#pragma once
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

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
//    at least 10 ms, the best of a few runs, in fused multiply-adds per second;
//  - gather: kernels/device_gather.h on 2^18 invocations over a table of kGatherTableWords words
//    (gather_table), its fetches per invocation raised until one dispatch takes at least 10 ms,
//    the best of a few runs, in texel fetches per second.
// All are timed by the wall time of their submit and wait, as the benchmarks that divide by them
// are. The limits are also in the run's context (copy_limit_bytes_per_second,
// fma_limit_per_second, gather_limit_per_second), so a result file says what its fractions are
// of.
struct DeviceLimits {
  double copy_bytes_per_second = 0.0;
  double fma_per_second = 0.0;
  double gather_per_second = 0.0;
};
// Null when there is no Vulkan device or a measurement failed (the reason goes to stderr once).
const DeviceLimits* device_limits();

// The words of the table the gather limit is measured on (device/gather and device_limits()): as
// many as the warp benchmarks' 640x480 image has pixels, its size as RGBX8 (a word a pixel), so
// that the fetches range over a working set of the warp's size (at random, where the warp's
// neighbouring cells read neighbouring pixels).
inline constexpr std::uint32_t kGatherTableWords = 640 * 480;
// The table's contents: `words` pseudo-random words, the same on every call.
std::vector<std::uint32_t> gather_table(std::uint32_t words);

// The roofline counters of a Vulkan kernel benchmark, to be added after its timed loop; the
// benchmark must be timed by wall clock (UseRealTime), as every Vulkan benchmark here is, since
// the rates are divided by its real time:
//  - bytes_min: the bytes an iteration must move at least, as the benchmark counts them (its
//    inputs read once, its outputs written once);
//  - flop_per_byte: ops_per_iteration / bytes_min, where an op is one arithmetic instruction of
//    the kernel's work per item (an FMA, a compare, a select: one each), estimated from the
//    shader as each benchmark's comment counts it;
//  - copy_fraction: (bytes_min per second of the benchmark's time) / the device's copy bandwidth;
//  - fma_fraction: (ops per second) / the device's FMA rate;
//  - gather_fraction: (gathers_per_iteration per second) / the device's gather rate, where a
//    gather is one texel fetch of one invocation at a data-dependent index, counted from the
//    shader as each benchmark's comment counts it.
// flop_per_byte and fma_fraction are left out where ops_per_iteration is 0 (a copy),
// gather_fraction where gathers_per_iteration is 0, the fractions where device_limits() is null.
// The fractions are rate counters over values already divided by the limit: plain fractions,
// though the console prints them with a "/s".
void add_roofline_counters(benchmark::State& state, double bytes_min, double ops_per_iteration,
                           double gathers_per_iteration = 0.0);

void register_warp_benchmarks();
void register_planner_benchmarks();
void register_sim_benchmarks();
void register_depth_benchmarks();
void register_camera_benchmarks();
void register_demo_benchmarks();
void register_device_benchmarks();

}  // namespace stepmap::bench
