#include "stepmap/conformance/device_limits.h"

#include <cmath>

#include "stepmap/conformance/case_codec.h"
#include "stepmap/conformance/prng.h"
#include "stepmap/core/file_checks.h"
#include "stepmap/kernels/device_copy.h"
#include "stepmap/kernels/device_fma.h"
#include "stepmap/kernels/device_gather.h"
#include "stepmap/reference/device_copy.h"
#include "stepmap/reference/device_fma.h"
#include "stepmap/reference/device_gather.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/context.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/submit_frame.h"

namespace stepmap::conformance {

namespace {

constexpr std::uint32_t kPoison = 0xDEADBEEFu;
constexpr std::uint32_t kSlack = 9;  // destination words past N, which must keep the poison
constexpr std::uint32_t kMaxCopyWords = 1u << 24;
constexpr std::uint32_t kMaxFmaInvocations = 1u << 20;
constexpr std::uint64_t kMaxFmaWork = std::uint64_t{1} << 25;  // invocations x iterations
constexpr std::uint32_t kMaxGatherTableWords = 1u << 22;
constexpr std::uint64_t kMaxGatherFetches = 1ull << 26;  // invocations x fetches, in a replay

Result<std::vector<std::uint32_t>> run_copy(vk::Context& ctx,
                                            const std::vector<std::uint32_t>& src) {
  const VkDeviceSize n = src.size();
  const auto blocks = [](VkDeviceSize words) {
    return (words + 3) / 4 * 16;
  };
  auto a = vk::StorageBuffer::create(ctx, blocks(n), vk::HostAccess::Write);
  if (!a) return a.error();
  auto b = vk::StorageBuffer::create(ctx, blocks(n + kSlack), vk::HostAccess::Read);
  if (!b) return b.error();
  auto k = kernels::DeviceCopyKernel::create(ctx, *a, *b, n);
  if (!k) return k.error();
  auto rec = vk::FrameRecorder::create(ctx);
  if (!rec) return rec.error();
  auto done = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
    STEPMAP_TRY(f.upload(*a, std::as_bytes(std::span(src))));
    STEPMAP_TRY(f.fill(*b, kPoison));
    STEPMAP_TRY(k->record(f));
    return f.download(*b);
  });
  if (!done) return done.error();
  return b->read_words(n + kSlack);
}

CaseResult judge_copy(vk::Context& ctx, const std::vector<std::uint32_t>& src, std::uint64_t seed,
                      const RunOptions& options) {
  CaseResult r;
  r.kernel = "device_copy";
  r.seed = seed;
  r.description = std::to_string(src.size()) + " words";
  auto got = run_copy(ctx, src);
  if (!got) {
    r.error = got.message();
    return r;
  }
  std::vector<std::uint32_t> expected(src.size() + kSlack, kPoison);
  reference::device_copy(src, expected);
  std::size_t differ = 0, past = 0;
  for (std::size_t i = 0; i < expected.size(); ++i)
    (i < src.size() ? differ : past) += (*got)[i] != expected[i];
  r.measures = {{"words that differ from the source", double(differ), 0},
                {"words past the end that changed", double(past), 0}};
  if (options.keep) {
    CaseFile f;
    f.kernel = r.kernel;
    f.seed = seed;
    f.put("input.words", src);
    f.put("expected.words", expected);
    f.put("actual.words", *got);
    r.file = std::move(f);
  }
  return r;
}

Result<std::vector<float>> run_fma(vk::Context& ctx, std::uint32_t invocations,
                                   const kernels::FmaParams& p) {
  auto k = kernels::DeviceFmaKernel::create(ctx, invocations);
  if (!k) return k.error();
  auto rec = vk::FrameRecorder::create(ctx);
  if (!rec) return rec.error();
  auto done = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
    STEPMAP_TRY(k->record(f, p));
    return k->record_download(f);
  });
  if (!done) return done.error();
  return k->read();
}

CaseResult judge_fma(vk::Context& ctx, std::uint32_t invocations, const kernels::FmaParams& p,
                     bool exact, std::uint64_t seed, const RunOptions& options) {
  CaseResult r;
  r.kernel = "device_fma";
  r.seed = seed;
  r.description = std::to_string(invocations) + " invocations x " + std::to_string(p.iterations) +
                  " iterations" + (exact ? ", exact" : "");
  auto got = run_fma(ctx, invocations, p);
  if (!got) {
    r.error = got.message();
    return r;
  }
  std::vector<float> expected;
  reference::device_fma(invocations, p.iterations, p.m, p.c, p.seed_scale, expected);
  double worst = 0;
  std::size_t missing = got->size() == expected.size() ? 0 : expected.size();
  for (std::size_t i = 0; i < expected.size() && i < got->size(); ++i) {
    const double e = expected[i], g = (*got)[i];
    const double rel = std::abs(g - e) / std::max(std::abs(e), 1e-30);
    worst = std::isfinite(rel) ? std::max(worst, rel) : 1e30;
  }
  r.measures = {
      {"relative error of an invocation's result", worst, exact ? 0.0 : kFmaRelativeTolerance},
      {"results missing", double(missing), 0}};
  if (options.keep) {
    CaseFile f;
    f.kernel = r.kernel;
    f.seed = seed;
    f.numbers["fma"] = {double(invocations), double(p.iterations), p.m, p.c, p.seed_scale};
    f.numbers["exact"] = {exact ? 1.0 : 0.0};
    f.put("expected.results", expected);
    f.put("actual.results", *got);
    r.file = std::move(f);
  }
  return r;
}

// One gather case: the table's words, the dispatch and its seed.
struct GatherCase {
  std::vector<std::uint32_t> table;
  std::uint32_t invocations = 0;
  std::uint32_t fetches = 0;
  std::uint32_t seed = 0;
};

Result<std::vector<std::uint32_t>> run_gather(vk::Context& ctx, const GatherCase& c) {
  const auto words = static_cast<std::uint32_t>(c.table.size());
  auto table = vk::StorageBuffer::create(ctx, VkDeviceSize{words} * 4, vk::HostAccess::Write,
                                         VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  if (!table) return table.error();
  auto k = kernels::DeviceGatherKernel::create(ctx, *table, words, c.invocations);
  if (!k) return k.error();
  auto rec = vk::FrameRecorder::create(ctx);
  if (!rec) return rec.error();
  auto done = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
    STEPMAP_TRY(f.upload(*table, std::as_bytes(std::span(c.table))));
    STEPMAP_TRY(k->record(f, c.fetches, c.seed));
    return k->record_download(f);
  });
  if (!done) return done.error();
  return k->read();
}

CaseResult judge_gather(vk::Context& ctx, const GatherCase& c, std::uint64_t seed,
                        const RunOptions& options) {
  CaseResult r;
  r.kernel = "device_gather";
  r.seed = seed;
  r.description = std::to_string(c.table.size()) + " table words, " +
                  std::to_string(c.invocations) + " invocations x " + std::to_string(c.fetches) +
                  " fetches";
  auto got = run_gather(ctx, c);
  if (!got) {
    r.error = got.message();
    return r;
  }
  std::vector<std::uint32_t> expected;
  reference::device_gather(c.table, c.invocations, c.fetches, c.seed, expected);
  // An output of the wrong length differs in every result.
  std::size_t differ = 0;
  if (got->size() != expected.size())
    differ = expected.size();
  else
    for (std::size_t i = 0; i < expected.size(); ++i) differ += (*got)[i] != expected[i];
  r.measures = {{"results that differ", double(differ), 0}};
  if (options.keep) {
    CaseFile f;
    f.kernel = r.kernel;
    f.seed = seed;
    f.numbers["gather"] = {double(c.invocations), double(c.fetches), double(c.seed)};
    f.put("input.table", c.table);
    f.put("expected.results", expected);
    f.put("actual.results", *got);
    r.file = std::move(f);
  }
  return r;
}

}  // namespace

CaseResult device_copy_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options) {
  Prng rng(seed);
  // Every residue modulo the 4-word block, from a single word to a few hundred thousand.
  const std::uint32_t n = rng.uniform() < 0.3 ? 1 + rng.below(8) : 1 + rng.below(300000);
  std::vector<std::uint32_t> src(n);
  for (auto& w : src) w = static_cast<std::uint32_t>(rng.next());
  return judge_copy(ctx, src, seed, options);
}

CaseResult device_copy_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options) {
  auto src = file.get<std::uint32_t>("input.words");
  if (!src || src->empty() || src->size() > kMaxCopyWords) {
    return refused_case("device_copy", file.seed,
                        src ? "input.words must hold 1 to 2^24 words" : src.message());
  }
  return judge_copy(ctx, *src, file.seed, options);
}

CaseResult device_fma_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options) {
  Prng rng(seed);
  kernels::FmaParams p;
  p.iterations = 1 + rng.below(512);
  const std::uint32_t invocations = 1 + rng.below(5000);
  // Half the cases exact: m = 1, c and the seed scale powers of two, so every value has at most
  // 22 significant bits and no rounding happens, fused or not, in any order; an iteration more
  // or less changes each result by c. The other half rounds, within the stated tolerance.
  const bool exact = rng.uniform() < 0.5;
  if (exact) {
    p.m = 1.0f;
    p.c = std::ldexp(1.0f, -static_cast<int>(1 + rng.below(6)));
    p.seed_scale = std::ldexp(1.0f, -10);
  } else {
    p.m = static_cast<float>(rng.uniform(0.5, 0.95));
    p.c = static_cast<float>(rng.uniform(0.01, 1.0));
  }
  return judge_fma(ctx, invocations, p, exact, seed, options);
}

CaseResult device_fma_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options) {
  CaseResult bad;
  bad.kernel = "device_fma";
  bad.seed = file.seed;
  auto n = file.number_list("fma", 5);
  if (!n) {
    bad.error = n.message();
    return bad;
  }
  const auto invocations = integer_in_range<std::uint32_t>((*n)[0]);
  const auto iterations = integer_in_range<std::uint32_t>((*n)[1]);
  if (!invocations || !iterations || *invocations < 1 || *invocations > kMaxFmaInvocations ||
      *iterations < 1 || *iterations > 65536 ||
      std::uint64_t{*invocations} * *iterations > kMaxFmaWork || !std::isfinite((*n)[2]) ||
      !std::isfinite((*n)[3]) || !std::isfinite((*n)[4])) {
    bad.error =
        "parameter 'fma': invocations, iterations, m, c, seed scale out of range (at most "
        "2^20 invocations, 65536 iterations, 2^25 of both)";
    return bad;
  }
  kernels::FmaParams p;
  p.iterations = *iterations;
  p.m = static_cast<float>((*n)[2]);
  p.c = static_cast<float>((*n)[3]);
  p.seed_scale = static_cast<float>((*n)[4]);
  auto exact = file.number("exact");
  return judge_fma(ctx, *invocations, p, exact && *exact != 0, file.seed, options);
}

CaseResult device_gather_generated(vk::Context& ctx, std::uint64_t seed,
                                   const RunOptions& options) {
  Prng rng(seed);
  GatherCase c;
  // Tables from a single word (every index 0) to 2^20 words (4 MiB, past most caches).
  const std::uint32_t words = rng.uniform() < 0.3 ? 1 + rng.below(64) : 1 + rng.below(1u << 20);
  c.table.resize(words);
  for (auto& w : c.table) w = static_cast<std::uint32_t>(rng.next());
  c.invocations = 1 + rng.below(5000);
  c.fetches = 1 + rng.below(64);
  c.seed = static_cast<std::uint32_t>(rng.next());
  return judge_gather(ctx, c, seed, options);
}

CaseResult device_gather_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options) {
  CaseResult bad;
  bad.kernel = "device_gather";
  bad.seed = file.seed;
  auto table = file.get<std::uint32_t>("input.table");
  auto n = file.number_list("gather", 3);
  if (!table || !n) {
    bad.error = !table ? table.message() : n.message();
    return bad;
  }
  if (table->empty() || table->size() > kMaxGatherTableWords) {
    bad.error = "input.table must hold 1 to 2^22 words";
    return bad;
  }
  const auto invocations = integer_in_range<std::uint32_t>((*n)[0]);
  const auto fetches = integer_in_range<std::uint32_t>((*n)[1]);
  const auto seed = integer_in_range<std::uint32_t>((*n)[2]);
  if (!invocations || !fetches || !seed || *invocations < 1 || *fetches < 1 ||
      std::uint64_t{*invocations} * *fetches > kMaxGatherFetches) {
    bad.error =
        "parameter 'gather': invocations, fetches (each at least 1, their product at most 2^26), "
        "seed (a 32-bit integer) out of range";
    return bad;
  }
  GatherCase c;
  c.table = std::move(*table);
  c.invocations = *invocations;
  c.fetches = *fetches;
  c.seed = *seed;
  return judge_gather(ctx, c, file.seed, options);
}

}  // namespace stepmap::conformance
