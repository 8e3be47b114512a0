#include "stepmap/bench/bench_common.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <span>

#include "stepmap/kernels/device_copy.h"
#include "stepmap/kernels/device_fma.h"
#include "stepmap/kernels/device_gather.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"

namespace stepmap::bench {

namespace {
std::optional<vk::Context> g_context;
std::string g_error;
bool g_tried = false;

constexpr int kLimitTries = 3;  // timed runs of each limit, the best kept
constexpr std::uint64_t kLimitCopyBytes = 64u << 20;
constexpr std::uint32_t kLimitFmaInvocations = 1u << 18;
constexpr double kLimitFmaSeconds = 0.01;  // the shortest FMA dispatch that is timed
constexpr std::uint32_t kLimitFmaMaxIterations = 1u << 20;
constexpr std::uint32_t kLimitGatherInvocations = 1u << 18;
constexpr double kLimitGatherSeconds = 0.01;  // the shortest gather dispatch that is timed
constexpr std::uint32_t kLimitGatherMaxFetches = 1u << 16;
constexpr std::uint32_t kLimitGatherSeed = 1;

// Every limit is timed by the wall time of its submit and wait, as the benchmarks whose
// fractions divide by them are (UseRealTime), on dispatches long enough that the submit weighs
// little.
// Records a frame with `record`, submits it and waits: the wall time of the submit and wait, in
// seconds.
Result<double> wall_timed_frame(vk::FrameRecorder& rec,
                                const std::function<Status(vk::FrameRecorder&)>& record) {
  STEPMAP_TRY(rec.begin());
  if (Status st = record(rec); !st) {
    rec.discard();
    return st.error();
  }
  const auto start = std::chrono::steady_clock::now();
  auto stats = rec.submit_and_wait();
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - start;
  if (!stats) return stats.error();
  return wall.count();
}

// The copy bandwidth (bytes read + bytes written per second) of kernels/device_copy.h.
Result<double> measure_copy(const vk::Context& ctx) {
  auto src = vk::StorageBuffer::create(ctx, kLimitCopyBytes, vk::HostAccess::None);
  if (!src) return src.error();
  auto dst = vk::StorageBuffer::create(ctx, kLimitCopyBytes, vk::HostAccess::None);
  if (!dst) return dst.error();
  auto rec = vk::FrameRecorder::create(ctx, 4);
  if (!rec) return rec.error();
  auto copy = kernels::DeviceCopyKernel::create(ctx, *src, *dst, kLimitCopyBytes / 4);
  if (!copy) return copy.error();
  // A first run, untimed, pays any lazy compile and touches every page of both buffers (the fill
  // the source's, so that no copy reads pages the system has not yet given it; the copy the
  // destination's).
  auto first = wall_timed_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
    STEPMAP_TRY(f.fill(*src, 0x5A5A5A5Au));
    return copy->record(f);
  });
  if (!first) return first.error();
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kLimitTries; ++k) {
    auto t = wall_timed_frame(*rec, [&](vk::FrameRecorder& f) { return copy->record(f); });
    if (!t) return t.error();
    best = std::min(best, *t);
  }
  return 2.0 * static_cast<double>(kLimitCopyBytes) / best;
}

// The FMA rate (fused multiply-adds per second) of kernels/device_fma.h, on dispatches long
// enough (kLimitFmaSeconds) that the ramp-up and the submit weigh little.
Result<double> measure_fma(const vk::Context& ctx) {
  auto fma = kernels::DeviceFmaKernel::create(ctx, kLimitFmaInvocations);
  if (!fma) return fma.error();
  auto rec = vk::FrameRecorder::create(ctx, 4);
  if (!rec) return rec.error();
  kernels::FmaParams params;
  params.iterations = 64;
  auto run = [&] {
    return wall_timed_frame(*rec, [&](vk::FrameRecorder& f) { return fma->record(f, params); });
  };
  double seconds = 0.0;
  for (;;) {
    auto t = run();
    if (!t) return t.error();
    seconds = *t;
    if (seconds >= kLimitFmaSeconds || params.iterations >= kLimitFmaMaxIterations) break;
    const double grow = std::clamp(1.2 * kLimitFmaSeconds / std::max(seconds, 1e-6), 2.0, 64.0);
    params.iterations = static_cast<std::uint32_t>(
        std::min<double>(kLimitFmaMaxIterations, std::ceil(params.iterations * grow)));
  }
  double best = seconds;
  for (int k = 1; k < kLimitTries; ++k) {
    auto t = run();
    if (!t) return t.error();
    best = std::min(best, *t);
  }
  const double fmas =
      static_cast<double>(kernels::fma_per_invocation(params.iterations)) * kLimitFmaInvocations;
  return fmas / best;
}

// The gather rate (texel fetches per second) of kernels/device_gather.h over gather_table's
// kGatherTableWords words, on dispatches long enough (kLimitGatherSeconds) that the ramp-up and
// the submit weigh little.
Result<double> measure_gather(const vk::Context& ctx) {
  const std::vector<std::uint32_t> words = gather_table(kGatherTableWords);
  auto table =
      vk::StorageBuffer::create(ctx, VkDeviceSize{kGatherTableWords} * 4, vk::HostAccess::Write,
                                VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  if (!table) return table.error();
  auto gather =
      kernels::DeviceGatherKernel::create(ctx, *table, kGatherTableWords, kLimitGatherInvocations);
  if (!gather) return gather.error();
  auto rec = vk::FrameRecorder::create(ctx, 4);
  if (!rec) return rec.error();
  std::uint32_t fetches = 16;
  // The first run, untimed, uploads the table and pays any lazy compile.
  auto first = wall_timed_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
    STEPMAP_TRY(f.upload(*table, std::as_bytes(std::span(words))));
    return gather->record(f, fetches, kLimitGatherSeed);
  });
  if (!first) return first.error();
  auto run = [&] {
    return wall_timed_frame(
        *rec, [&](vk::FrameRecorder& f) { return gather->record(f, fetches, kLimitGatherSeed); });
  };
  double seconds = 0.0;
  for (;;) {
    auto t = run();
    if (!t) return t.error();
    seconds = *t;
    if (seconds >= kLimitGatherSeconds || fetches >= kLimitGatherMaxFetches) break;
    const double grow = std::clamp(1.2 * kLimitGatherSeconds / std::max(seconds, 1e-6), 2.0, 64.0);
    fetches = static_cast<std::uint32_t>(
        std::min<double>(kLimitGatherMaxFetches, std::ceil(fetches * grow)));
  }
  double best = seconds;
  for (int k = 1; k < kLimitTries; ++k) {
    auto t = run();
    if (!t) return t.error();
    best = std::min(best, *t);
  }
  return static_cast<double>(fetches) * kLimitGatherInvocations / best;
}

std::optional<DeviceLimits> measure_limits() {
  std::string why;
  vk::Context* ctx = vulkan_context(&why);
  if (!ctx) return std::nullopt;  // every Vulkan benchmark says why it skips
  DeviceLimits limits;
  auto copy = measure_copy(*ctx);
  auto fma = copy ? measure_fma(*ctx) : Result<double>(copy.error());
  auto gather = fma ? measure_gather(*ctx) : Result<double>(fma.error());
  if (!gather) {  // the first failure, passed along
    std::fprintf(stderr, "stepmap_bench: the device's limits were not measured: %s\n",
                 gather.message().c_str());
    return std::nullopt;
  }
  limits.copy_bytes_per_second = *copy;
  limits.fma_per_second = *fma;
  limits.gather_per_second = *gather;
  return limits;
}
}  // namespace

vk::Context* vulkan_context(std::string* why) {
  if (!g_tried) {
    g_tried = true;
    auto ctx = vk::Context::create(vk::ContextOptions{});
    if (ctx) {
      g_context.emplace(std::move(ctx.value()));
    } else {
      g_error = ctx.message();
    }
  }
  if (!g_context && why) *why = g_error;
  return g_context ? &*g_context : nullptr;
}

void release_vulkan() {
  g_context.reset();
}

std::vector<std::uint32_t> gather_table(std::uint32_t words) {
  // SplitMix64 of the index: fixed, and spread over all 32 bits.
  std::vector<std::uint32_t> table(words);
  for (std::uint32_t i = 0; i < words; ++i) {
    std::uint64_t z = 0x9E3779B97F4A7C15ull * (std::uint64_t{i} + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    table[i] = static_cast<std::uint32_t>((z ^ (z >> 31)) >> 32);
  }
  return table;
}

const DeviceLimits* device_limits() {
  static const std::optional<DeviceLimits> limits = measure_limits();
  return limits ? &*limits : nullptr;
}

void add_roofline_counters(benchmark::State& state, double bytes_min, double ops_per_iteration,
                           double gathers_per_iteration) {
  using benchmark::Counter;
  const bool computes = ops_per_iteration > 0.0;
  state.counters["bytes_min"] = bytes_min;
  if (computes && bytes_min > 0.0) state.counters["flop_per_byte"] = ops_per_iteration / bytes_min;
  const DeviceLimits* limits = device_limits();
  if (!limits || state.iterations() == 0) return;
  const double iterations = static_cast<double>(state.iterations());
  // kIsRate divides by the benchmark's time (its real time under UseRealTime), so a value of
  // bytes / (bytes per second) becomes the fraction of the limit.
  state.counters["copy_fraction"] =
      Counter(bytes_min * iterations / limits->copy_bytes_per_second, Counter::kIsRate);
  if (computes) {
    state.counters["fma_fraction"] =
        Counter(ops_per_iteration * iterations / limits->fma_per_second, Counter::kIsRate);
  }
  if (gathers_per_iteration > 0.0) {
    state.counters["gather_fraction"] =
        Counter(gathers_per_iteration * iterations / limits->gather_per_second, Counter::kIsRate);
  }
}

}  // namespace stepmap::bench
