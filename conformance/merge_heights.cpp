#include "stepmap/conformance/merge_heights.h"

#include <bit>
#include <cmath>
#include <limits>
#include <optional>

#include "stepmap/conformance/case_codec.h"
#include "stepmap/conformance/depth_points.h"
#include "stepmap/core/file_checks.h"
#include "stepmap/core/height_map.h"
#include "stepmap/kernels/device_height_map.h"
#include "stepmap/kernels/median_heights.h"
#include "stepmap/kernels/merge_heights.h"
#include "stepmap/reference/median_heights.h"
#include "stepmap/reference/merge_heights.h"
#include "stepmap/reference/scatter_max_heights.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/context.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/submit_frame.h"

namespace stepmap::conformance {

namespace {

constexpr std::uint32_t kMaxPointsPerFrame = 1u << 22;
constexpr std::uint32_t kMaxFrames = 8;

bool same_height(float a, float b) {
  return std::isnan(a)
             ? std::isnan(b)
             : !std::isnan(b) && std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

// The reference's map after every frame, as the kernels merge them.
reference::HeightLayers reference_map(const HeightCase& c) {
  const std::size_t n = c.grid.cell_count();
  reference::HeightLayers map{std::vector<float>(n, std::numeric_limits<float>::quiet_NaN()),
                              std::vector<std::uint32_t>(n, 0),
                              std::vector<std::uint32_t>(n, kNeverSeen)};
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    std::vector<std::uint32_t> heights, counts;
    reference::scatter_max_heights(c.frames[k], c.grid, heights, counts);
    const bool last = k + 1 == c.frames.size();
    reference::merge_heights(heights, counts, static_cast<std::uint32_t>(k + 1),
                             c.cumulative && last, map);
  }
  return map;
}

Status record_frames(vk::Context& ctx, const HeightCase& c, vk::StorageBuffer& buffer,
                     kernels::ScatterMaxKernel& scatter, kernels::MergeHeightsKernel& merge,
                     kernels::DeviceHeightMap& map) {
  auto rec = vk::FrameRecorder::create(ctx);
  if (!rec) return rec.error();
  auto cleared = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) { return map.record_clear(f); });
  if (!cleared) return cleared.error();
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    const bool last = k + 1 == c.frames.size();
    const auto& points = c.frames[k];
    auto done = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
      STEPMAP_TRY(f.upload(buffer, std::as_bytes(std::span(points))));
      STEPMAP_TRY(scatter.record(f, static_cast<std::uint32_t>(points.size())));
      return merge.record(f, static_cast<std::uint32_t>(k + 1), c.cumulative && last);
    });
    if (!done) return done.error();
  }
  return ok_status();
}

CaseResult judge(vk::Context& ctx, const std::string& which, const HeightCase& c,
                 std::uint64_t seed, const RunOptions& options) {
  CaseResult r;
  r.kernel = which;
  r.seed = seed;
  r.description = "grid " + std::to_string(c.grid.width) + "x" + std::to_string(c.grid.height) +
                  ", " + std::to_string(c.frames.size()) + " frames" +
                  (c.cumulative ? ", cumulative max" : "") + ", median radius " +
                  std::to_string(c.radius);
  auto out = run_height_kernels(ctx, c);
  if (!out) {
    r.error = out.message();
    return r;
  }
  r.measures =
      which == "merge_heights" ? merge_heights_measures(c, *out) : median_heights_measures(c, *out);
  if (options.keep) {
    CaseFile f;
    f.kernel = which;
    f.seed = seed;
    put_height_case(f, c);
    const auto ref = reference_map(c);
    f.put("expected.heights", ref.height);
    f.put("expected.counts", ref.count);
    f.put("expected.last_seen", ref.last_seen);
    std::vector<float> filtered;
    reference::median_heights(out->heights, c.grid, c.radius, c.min_known, filtered);
    f.put("expected.filtered", filtered);
    f.put("actual.heights", out->heights);
    f.put("actual.counts", out->counts);
    f.put("actual.last_seen", out->last_seen);
    f.put("actual.filtered", out->filtered);
    r.file = std::move(f);
  }
  return r;
}

CaseResult generated(vk::Context& ctx, const std::string& which, std::uint64_t seed,
                     const RunOptions& options) {
  Prng rng(seed);
  HeightCase c = random_height_case(rng, 20000);
  c.request = draw_scatter_request(ctx, rng, options);
  return judge(ctx, which, c, seed, options);
}

CaseResult replay(vk::Context& ctx, const std::string& which, const CaseFile& file,
                  const RunOptions& options) {
  auto c = get_height_case(file);
  if (!c) {
    return refused_case(which, file.seed, c.message());
  }
  if (options.portable_only) c->request = kernels::ScatterRequest::Portable;
  return judge(ctx, which, *c, file.seed, options);
}

}  // namespace

HeightCase random_height_case(Prng& rng, std::uint32_t n) {
  HeightCase c;
  c.grid = *grid_from_extent(0, 0, rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5), 0.02);
  c.cumulative = rng.uniform() < 0.5;
  c.radius = rng.uniform() < 0.5 ? 1u : 2u;
  c.min_known = c.radius == 1 ? 5u : 13u;
  for (int frame = 0; frame < 2; ++frame) {
    // Points over part of the grid only (so some cells stay unknown), heights -0.2 .. 0.6 m.
    std::vector<reference::Point4> points;
    const double extent = rng.uniform(0.4, 0.9);
    for (std::uint32_t i = 0; i < n; ++i) {
      const float x = static_cast<float>(rng.uniform(0, extent * c.grid.width_m()));
      const float y = static_cast<float>(rng.uniform(0, extent * c.grid.height_m()));
      // Scattered single-cell holes inside the observed region (the median's fill case).
      const auto ci = static_cast<long>(x / 0.02f), cj = static_cast<long>(y / 0.02f);
      const bool hole = (ci * 7 + cj * 13) % 23 == 0;
      points.push_back({x, y, static_cast<float>(rng.uniform(-0.2, 0.6)),
                        !hole && rng.uniform() < 0.9 ? 1.0f : 0.0f});
    }
    c.frames.push_back(std::move(points));
  }
  return c;
}

Result<HeightOutput> run_height_kernels(vk::Context& ctx, const HeightCase& c) {
  std::size_t most = 1;
  for (const auto& f : c.frames) most = std::max(most, f.size());
  auto buffer = vk::StorageBuffer::create(ctx, VkDeviceSize{most} * 16, vk::HostAccess::Write,
                                          VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  if (!buffer) return buffer.error();
  auto scatter = kernels::ScatterMaxKernel::create(ctx, c.grid, *buffer,
                                                   static_cast<std::uint32_t>(most), c.request);
  if (!scatter) return scatter.error();
  auto map = kernels::DeviceHeightMap::create(ctx, c.grid);
  if (!map) return map.error();
  auto merge = kernels::MergeHeightsKernel::create(ctx, *scatter, *map);
  if (!merge) return merge.error();
  auto median = kernels::MedianHeightsKernel::create(ctx, *map);
  if (!median) return median.error();
  if (Status s = record_frames(ctx, c, *buffer, *scatter, *merge, *map); !s.ok()) return s.error();
  auto rec = vk::FrameRecorder::create(ctx);
  if (!rec) return rec.error();
  auto done = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
    STEPMAP_TRY(median->record(f, c.radius, c.min_known));
    STEPMAP_TRY(map->record_download(f));
    return median->record_download(f);
  });
  if (!done) return done.error();
  HeightOutput out;
  out.heights = map->read_heights().height;
  out.counts = map->read_counts();
  out.last_seen = map->read_last_seen();
  out.filtered = median->read_filtered().height;
  return out;
}

std::vector<Measure> merge_heights_measures(const HeightCase& c, const HeightOutput& out) {
  const auto ref = reference_map(c);
  std::size_t heights = 0, counts = 0, stamps = 0;
  for (std::size_t i = 0; i < c.grid.cell_count(); ++i) {
    heights += i >= out.heights.size() || !same_height(out.heights[i], ref.height[i]);
    counts += i >= out.counts.size() || out.counts[i] != ref.count[i];
    stamps += i >= out.last_seen.size() || out.last_seen[i] != ref.last_seen[i];
  }
  return {{"cells whose height differs (bit-exact, NaN = unknown)", double(heights), 0},
          {"cells whose count differs", double(counts), 0},
          {"cells whose frame stamp differs", double(stamps), 0}};
}

std::vector<Measure> median_heights_measures(const HeightCase& c, const HeightOutput& out) {
  std::vector<float> ref;
  reference::median_heights(out.heights, c.grid, c.radius, c.min_known, ref);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < ref.size(); ++i)
    differ += i >= out.filtered.size() || !same_height(out.filtered[i], ref[i]);
  return {{"cells whose filtered height differs (bit-exact, NaN = unknown)", double(differ), 0}};
}

void put_height_case(CaseFile& f, const HeightCase& c) {
  put_grid(f, "grid", c.grid);
  f.numbers["cumulative"] = {c.cumulative ? 1.0 : 0.0};
  f.numbers["median"] = {double(c.radius), double(c.min_known)};
  f.numbers["native_float"] = {c.request == kernels::ScatterRequest::Native ? 1.0 : 0.0};
  f.numbers["frames"] = {double(c.frames.size())};
  for (std::size_t k = 0; k < c.frames.size(); ++k)
    f.put("input.points." + std::to_string(k + 1), c.frames[k]);
}

Result<HeightCase> get_height_case(const CaseFile& f) {
  HeightCase c;
  auto grid = get_grid(f, "grid");
  if (!grid) return grid.error();
  c.grid = *grid;
  auto cumulative = f.number("cumulative");
  auto median = f.number_list("median", 2);
  auto native = f.number("native_float");
  auto frames = get_count(f, "frames", 1, kMaxFrames);
  if (!cumulative || !median || !native || !frames)
    return make_error("the case lacks 'cumulative', 'median', 'native_float' or 'frames'");
  c.cumulative = *cumulative != 0;
  c.radius = (*median)[0] == 2 ? 2u : 1u;
  const auto min_known = integer_in_range<std::uint32_t>((*median)[1]);
  if (((*median)[0] != 1 && (*median)[0] != 2) || !min_known || *min_known > 25)
    return make_error("parameter 'median': a radius of 1 or 2 and a neighbour count up to 25");
  c.min_known = *min_known;
  c.request = *native != 0 ? kernels::ScatterRequest::Native : kernels::ScatterRequest::Portable;
  for (std::uint32_t k = 1; k <= *frames; ++k) {
    auto points = f.get<reference::Point4>("input.points." + std::to_string(k));
    if (!points) return points.error();
    if (points->empty() || points->size() > kMaxPointsPerFrame)
      return make_error("input.points." + std::to_string(k) + ": 1 to " +
                        std::to_string(kMaxPointsPerFrame) + " points");
    c.frames.push_back(std::move(*points));
  }
  return c;
}

CaseResult merge_heights_generated(vk::Context& ctx, std::uint64_t seed,
                                   const RunOptions& options) {
  return generated(ctx, "merge_heights", seed, options);
}
CaseResult merge_heights_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options) {
  return replay(ctx, "merge_heights", file, options);
}
CaseResult median_heights_generated(vk::Context& ctx, std::uint64_t seed,
                                    const RunOptions& options) {
  return generated(ctx, "median_heights", seed, options);
}
CaseResult median_heights_replay(vk::Context& ctx, const CaseFile& file,
                                 const RunOptions& options) {
  return replay(ctx, "median_heights", file, options);
}

}  // namespace stepmap::conformance
