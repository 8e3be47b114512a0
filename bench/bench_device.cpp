// device/<what>/<size>: the device's own limits, the ceilings the Vulkan kernel benchmarks'
// roofline counters (bench_common.h, add_roofline_counters) are measured against.
//  - device/copy/<size>: kernels/device_copy.h, <size> MiB device memory to device memory;
//    bytes_per_second counts bytes read + bytes written (2 x size per iteration), the convention
//    of STREAM's copy and of device_limits();
//  - device/upload/<size>, device/download/<size>: host to device and back through the path the
//    kernels use (vk::FrameRecorder upload and download of a vk::StorageBuffer: a memcpy into
//    mapped device memory, or into a staging buffer plus a transfer copy); a download is done
//    when the bytes are in a host vector (preallocated), as the kernels' read functions leave
//    them; bytes_per_second counts the size once;
//  - device/fma: kernels/device_fma.h, in fused multiply-adds per second (fma_per_second, and
//    items_per_second: one item is one FMA);
//  - device/gather: kernels/device_gather.h over a table of kGatherTableWords words
//    (bench_common.h), in texel fetches per second (gathers_per_second, and items_per_second: one
//    item is one fetch).
// All are timed by wall clock. The copy, the FMA and the gather kernel also report their GPU time
// (gpu_ms, from the recorder's timestamps, which time dispatches only: the transfers have none).
// Each output is checked against its reference (reference/device_copy.h, reference/device_fma.h,
// reference/device_gather.h) before it is timed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "stepmap/bench/bench_common.h"
#include "stepmap/conformance/device_limits.h"
#include "stepmap/kernels/device_copy.h"
#include "stepmap/kernels/device_fma.h"
#include "stepmap/kernels/device_gather.h"
#include "stepmap/reference/device_copy.h"
#include "stepmap/reference/device_fma.h"
#include "stepmap/reference/device_gather.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/submit_frame.h"

namespace stepmap::bench {

namespace {

// The FMA benchmark's dispatch: 2^18 invocations of 1024 iterations, 2^31 FMAs.
constexpr std::uint32_t kFmaInvocations = 1u << 18;
constexpr std::uint32_t kFmaIterations = 1024;

// The gather benchmark's dispatch: 2^18 invocations of 128 fetches, 2^25 fetches.
constexpr std::uint32_t kGatherInvocations = 1u << 18;
constexpr std::uint32_t kGatherFetches = 128;
constexpr std::uint32_t kGatherSeed = 1;
// The gather's arithmetic per fetch, for add_roofline_counters: the index's multiply-high, the
// XOR with the fetched word and the multiply of the chain's step.
constexpr double kGatherOpsPerFetch = 3.0;

// The process's Vulkan context, or null after SkipWithError.
vk::Context* context_or_skip(benchmark::State& state) {
  std::string why;
  vk::Context* ctx = vulkan_context(&why);
  if (!ctx) state.SkipWithError(("no Vulkan device: " + why).c_str());
  return ctx;
}

// Odd (so never the 0 the destination is cleared to) and different from word to word.
std::vector<std::uint32_t> word_pattern(std::size_t words) {
  std::vector<std::uint32_t> w(words);
  for (std::size_t i = 0; i < words; ++i) w[i] = (static_cast<std::uint32_t>(i) * 2654435761u) | 1u;
  return w;
}

// A source buffer the host writes, a destination it reads, and the copy between them.
struct CopySetup {
  vk::StorageBuffer src, dst;
  std::optional<kernels::DeviceCopyKernel> copy;
  std::optional<vk::FrameRecorder> rec;
};

Result<CopySetup> make_copy_setup(const vk::Context& ctx, std::uint64_t bytes) {
  auto src = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Write);
  if (!src) return src.error();
  auto dst = vk::StorageBuffer::create(ctx, bytes, vk::HostAccess::Read);
  if (!dst) return dst.error();
  auto rec = vk::FrameRecorder::create(ctx);
  if (!rec) return rec.error();
  CopySetup s{std::move(*src), std::move(*dst), std::nullopt, std::move(*rec)};
  auto copy = kernels::DeviceCopyKernel::create(ctx, s.src, s.dst, bytes / 4);
  if (!copy) return copy.error();
  s.copy.emplace(std::move(*copy));
  return s;
}

// Uploads `pattern` into the source, clears the destination, copies and downloads it: whether
// the destination then holds what reference::device_copy gives.
bool copy_verified(CopySetup& s, const std::vector<std::uint32_t>& pattern) {
  vk::FrameRecorder& rec = *s.rec;
  const bool ran = rec.begin().ok() && rec.upload(s.src, std::as_bytes(std::span(pattern))).ok() &&
                   rec.fill(s.dst, 0u).ok() && s.copy->record(rec).ok() &&
                   rec.download(s.dst).ok() && rec.submit_and_wait().ok();
  if (!ran) return false;
  std::vector<std::uint32_t> expected(pattern.size(), 0u);
  reference::device_copy(pattern, expected);
  return s.dst.read_words(pattern.size()) == expected;
}

enum class Transfer { Copy, Upload, Download };

// One iteration of each kind: the frame it records and submits, and (download) the read.
Result<vk::FrameStats> transfer_once(CopySetup& s, Transfer kind,
                                     const std::vector<std::uint32_t>& pattern,
                                     std::vector<std::byte>& host) {
  vk::FrameRecorder& rec = *s.rec;
  STEPMAP_TRY(rec.begin());
  Status st = kind == Transfer::Copy     ? s.copy->record(rec)
              : kind == Transfer::Upload ? rec.upload(s.src, std::as_bytes(std::span(pattern)))
                                         : rec.download(s.dst);
  if (!st) {
    rec.discard();
    return st.error();
  }
  auto stats = rec.submit_and_wait();
  if (stats && kind == Transfer::Download)
    std::memcpy(host.data(), s.dst.host_bytes().data(), host.size());
  return stats;
}

void transfer_vulkan(benchmark::State& state, Transfer kind, std::uint64_t bytes) {
  vk::Context* ctx = context_or_skip(state);
  if (!ctx) return;
  auto setup = make_copy_setup(*ctx, bytes);
  if (!setup) {
    state.SkipWithError(setup.message().c_str());
    return;
  }
  // Verify before timing: the copy, and through it the upload into the source and the download
  // of the destination, against the reference.
  const std::vector<std::uint32_t> pattern = word_pattern(bytes / 4);
  if (!copy_verified(*setup, pattern)) {
    state.SkipWithError("kernel output disagrees with the reference");
    return;
  }
  std::vector<std::byte> host(kind == Transfer::Download ? bytes : 0);
  double gpu_ms = 0.0;
  for (auto _ : state) {
    auto stats = transfer_once(*setup, kind, pattern, host);
    if (!stats) {
      state.SkipWithError(stats.message().c_str());
      break;
    }
    gpu_ms += stats->gpu_ms;
    benchmark::DoNotOptimize(host.data());
  }
  const double moved = static_cast<double>(kind == Transfer::Copy ? 2 * bytes : bytes);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * moved));
  if (kind == Transfer::Copy) {
    state.counters["gpu_ms"] = benchmark::Counter(gpu_ms, benchmark::Counter::kAvgIterations);
    add_roofline_counters(state, moved, 0.0);
  }
  const bool staged = kind == Transfer::Download ? setup->dst.staged() : setup->src.staged();
  state.SetLabel(ctx->device_label() + (kind == Transfer::Copy ? ""
                                        : staged               ? ", staging"
                                                               : ", mapped"));
}

// Whether the FMA kernel agrees with the reference on a small dispatch (1000 invocations, not a
// multiple of the workgroup, so the bounds check runs too), and `exact`: whether bit for bit.
// 19 iterations (not a multiple of the shader's unrolled trip, so its remainder loop runs) and
// large seeds, so that each result still depends on its invocation's seeds (the accumulators
// converge to c / (1 - m) = 1). The tolerance is the conformance suite's for rounding cases
// (conformance/device_limits.h).
bool fma_verified(vk::Context& ctx, bool& exact) {
  constexpr std::uint32_t kInvocations = 1000;
  kernels::FmaParams params;
  params.iterations = 19;
  params.seed_scale = 1.0f / 1024.0f;
  auto fma = kernels::DeviceFmaKernel::create(ctx, kInvocations);
  auto rec = vk::FrameRecorder::create(ctx);
  if (!fma || !rec) return false;
  if (!(rec->begin().ok() && fma->record(*rec, params).ok() && fma->record_download(*rec).ok() &&
        rec->submit_and_wait().ok()))
    return false;
  const std::vector<float> got = fma->read();
  std::vector<float> want;
  reference::device_fma(kInvocations, params.iterations, params.m, params.c, params.seed_scale,
                        want);
  exact = true;
  for (std::size_t i = 0; i < want.size(); ++i) {
    exact = exact && got[i] == want[i];
    if (!(std::abs(got[i] - want[i]) <= conformance::kFmaRelativeTolerance * std::abs(want[i])))
      return false;
  }
  return true;
}

void fma_vulkan(benchmark::State& state) {
  vk::Context* ctx = context_or_skip(state);
  if (!ctx) return;
  bool exact = false;
  if (!fma_verified(*ctx, exact)) {
    state.SkipWithError("kernel output disagrees with the reference");
    return;
  }
  auto fma = kernels::DeviceFmaKernel::create(*ctx, kFmaInvocations);
  auto rec = vk::FrameRecorder::create(*ctx);
  if (!fma || !rec) {
    state.SkipWithError("device buffers could not be created");
    return;
  }
  kernels::FmaParams params;
  params.iterations = kFmaIterations;
  double gpu_ms = 0.0;
  for (auto _ : state) {
    auto stats = vk::submit_frame(
        *rec, [&](vk::FrameRecorder& f) -> Status { return fma->record(f, params); });
    if (!stats) {
      state.SkipWithError(stats.message().c_str());
      break;
    }
    gpu_ms += stats->gpu_ms;
  }
  const double fmas =
      static_cast<double>(kernels::fma_per_invocation(params.iterations)) * kFmaInvocations;
  const double total = fmas * static_cast<double>(state.iterations());
  state.SetItemsProcessed(static_cast<std::int64_t>(total));
  state.counters["fma_per_second"] = benchmark::Counter(total, benchmark::Counter::kIsRate);
  state.counters["gpu_ms"] = benchmark::Counter(gpu_ms, benchmark::Counter::kAvgIterations);
  state.counters["fma_exact"] = exact ? 1.0 : 0.0;  // the device fused as std::fma does
  // One float written per invocation; the FMAs are the ops.
  add_roofline_counters(state, 4.0 * kFmaInvocations, fmas);
  state.SetLabel(ctx->device_label());
}

// The gather table on the device, with gather_table's words uploaded into it through `rec`;
// then whether the gather kernel agrees with the reference bit for bit on a small dispatch over
// it (1000 invocations, not a multiple of the workgroup, so the bounds check runs; 61 fetches, not
// a multiple of the chains, so the last partial round runs).
Result<vk::StorageBuffer> gather_table_verified(vk::Context& ctx, vk::FrameRecorder& rec,
                                                bool& verified) {
  const std::vector<std::uint32_t> words = gather_table(kGatherTableWords);
  auto table =
      vk::StorageBuffer::create(ctx, VkDeviceSize{kGatherTableWords} * 4, vk::HostAccess::Write,
                                VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  if (!table) return table.error();
  constexpr std::uint32_t kInvocations = 1000, kFetches = 61;
  auto gather = kernels::DeviceGatherKernel::create(ctx, *table, kGatherTableWords, kInvocations);
  if (!gather) return gather.error();
  STEPMAP_TRY(rec.begin());
  Status st = rec.upload(*table, std::as_bytes(std::span(words)));
  if (st) st = gather->record(rec, kFetches, kGatherSeed);
  if (st) st = gather->record_download(rec);
  if (!st) {
    rec.discard();
    return st.error();
  }
  auto stats = rec.submit_and_wait();
  if (!stats) return stats.error();
  std::vector<std::uint32_t> want;
  reference::device_gather(words, kInvocations, kFetches, kGatherSeed, want);
  verified = gather->read() == want;
  return std::move(*table);
}

void gather_vulkan(benchmark::State& state) {
  vk::Context* ctx = context_or_skip(state);
  if (!ctx) return;
  auto rec = vk::FrameRecorder::create(*ctx);
  if (!rec) {
    state.SkipWithError(rec.message().c_str());
    return;
  }
  bool verified = false;
  auto table = gather_table_verified(*ctx, *rec, verified);
  if (!table || !verified) {
    state.SkipWithError(!table ? table.message().c_str()
                               : "kernel output disagrees with the reference");
    return;
  }
  auto gather =
      kernels::DeviceGatherKernel::create(*ctx, *table, kGatherTableWords, kGatherInvocations);
  if (!gather) {
    state.SkipWithError(gather.message().c_str());
    return;
  }
  double gpu_ms = 0.0;
  for (auto _ : state) {
    auto stats = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
      return gather->record(f, kGatherFetches, kGatherSeed);
    });
    if (!stats) {
      state.SkipWithError(stats.message().c_str());
      break;
    }
    gpu_ms += stats->gpu_ms;
  }
  const double fetches = static_cast<double>(kGatherFetches) * kGatherInvocations;
  const double total = fetches * static_cast<double>(state.iterations());
  state.SetItemsProcessed(static_cast<std::int64_t>(total));
  state.counters["gathers_per_second"] = benchmark::Counter(total, benchmark::Counter::kIsRate);
  state.counters["gpu_ms"] = benchmark::Counter(gpu_ms, benchmark::Counter::kAvgIterations);
  // The least it moves: the table read once and one uint written per invocation.
  add_roofline_counters(state, 4.0 * (kGatherTableWords + kGatherInvocations),
                        kGatherOpsPerFetch * fetches, fetches);
  state.SetLabel(ctx->device_label());
}

}  // namespace

void register_device_benchmarks() {
  for (std::uint64_t mib : {1u, 16u, 64u}) {
    const std::string size = std::to_string(mib) + "M";
    const std::uint64_t bytes = mib << 20;
    for (const auto& [name, kind] :
         {std::pair{"copy", Transfer::Copy}, std::pair{"upload", Transfer::Upload},
          std::pair{"download", Transfer::Download}}) {
      benchmark::RegisterBenchmark(("device/" + std::string(name) + "/" + size).c_str(),
                                   transfer_vulkan, kind, bytes)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  benchmark::RegisterBenchmark("device/fma", fma_vulkan)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("device/gather", gather_vulkan)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

}  // namespace stepmap::bench
