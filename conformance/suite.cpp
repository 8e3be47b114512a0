#include "stepmap/conformance/suite.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "stepmap/conformance/depth_points.h"
#include "stepmap/conformance/device_limits.h"
#include "stepmap/conformance/merge_heights.h"
#include "stepmap/conformance/segment_floor.h"
#include "stepmap/conformance/warp_ground.h"

namespace stepmap::conformance {

namespace {

const KernelEntry kEntries[] = {
    {"device_copy", "N words device to device, N of every residue of the 16-byte block",
     "exact; no word past N changes", device_copy_generated, device_copy_replay},
    {"device_fma", "chains of fused multiply-adds (the benchmarks' compute peak)",
     "relative 1e-5 per invocation (fma may be unfused, the sum reordered)", device_fma_generated,
     device_fma_replay},
    {"device_gather",
     "chains of texel fetches at data-dependent indices into a random table (the benchmarks' "
     "gather peak)",
     "bit-exact", device_gather_generated, device_gather_replay},
    {"depth_points", "range frames to world points, with filters, offsets and robot boxes",
     "1e-6 (1 + |t| + 3 d |ray|) m per coordinate; validity exact but at a filter's threshold",
     depth_points_generated, depth_points_replay},
    {"median_heights", "the unknown-aware 3x3 / 5x5 median of a merged height map", "bit-exact",
     median_heights_generated, median_heights_replay},
    {"merge_heights", "two frames' height grids into the map, by replacement or cumulative max",
     "bit-exact", merge_heights_generated, merge_heights_replay},
    {"morph_mask", "the opening of the obstacle mask by elements of 1 to 63 cells", "exact",
     morph_mask_generated, morph_mask_replay},
    {"occupancy_from_mask", "the opened mask into occupancy grids of other resolutions", "exact",
     occupancy_from_mask_generated, occupancy_from_mask_replay},
    {"scatter_max_heights", "a frame's points into the per-cell maximum height and count",
     "bit-exact", scatter_max_heights_generated, scatter_max_heights_replay},
    {"segment_floor", "mosaic cells into floor, unknown, robot and colour-class values",
     "exact but within 1e-4 m of a robot box's edge (at most 2 cells)", segment_floor_generated,
     segment_floor_replay},
    {"warp_ground", "a distorted camera image onto the floor grid",
     "colour within 2 (1 on 99.9 % of cells); mask exact but within 0.01 px of a boundary",
     warp_ground_generated, warp_ground_replay},
};

}  // namespace

double Measure::ratio() const {
  if (limit > 0) return value / limit;
  return value <= 0 ? 0.0 : std::numeric_limits<double>::infinity();
}

CaseResult refused_case(std::string kernel, std::uint64_t seed, std::string error) {
  CaseResult r;
  r.kernel = std::move(kernel);
  r.seed = seed;
  r.error = std::move(error);
  return r;
}

bool CaseResult::pass() const {
  if (!error.empty() || measures.empty()) return false;
  return std::all_of(measures.begin(), measures.end(), [](const Measure& m) { return m.pass(); });
}

const Measure* CaseResult::worst() const {
  const Measure* w = nullptr;
  for (const Measure& m : measures) {
    // A failing measure outranks any passing one; among equals the larger ratio.
    if (!w || (!m.pass() && w->pass()) || (m.pass() == w->pass() && m.ratio() > w->ratio())) w = &m;
  }
  return w;
}

std::span<const KernelEntry> kernel_entries() {
  return kEntries;
}

const KernelEntry* find_kernel(std::string_view name) {
  for (const KernelEntry& e : kEntries)
    if (e.name == name) return &e;
  return nullptr;
}

bool worse(const CaseResult& a, const CaseResult& b) {
  if (a.error.empty() != b.error.empty()) return !a.error.empty();
  if (a.pass() != b.pass()) return !a.pass();
  const Measure* wa = a.worst();
  const Measure* wb = b.worst();
  if (!wa || !wb) return wb != nullptr;
  return wa->ratio() > wb->ratio();
}

void add_case(KernelSummary& s, CaseResult r) {
  for (const std::string& f : r.features)
    if (std::find(s.features.begin(), s.features.end(), f) == s.features.end())
      s.features.push_back(f);
  if (s.cases == 0 || worse(r, s.worst)) {
    s.worst = r;
    s.worst.file.reset();
  }
  ++s.cases;
  if (!r.pass()) {
    ++s.failed;
    s.failures.push_back(std::move(r));
  }
}

KernelSummary run_cases(vk::Context& ctx, const KernelEntry& entry, std::uint32_t cases,
                        std::uint64_t seed, const RunOptions& options) {
  KernelSummary s;
  s.kernel = std::string(entry.name);
  for (std::uint32_t i = 0; i < cases; ++i) {
    CaseResult r = entry.generated(ctx, case_seed(seed, entry.name, i), options);
    r.origin = "generated";
    add_case(s, std::move(r));
  }
  return s;
}

std::uint64_t case_seed(std::uint64_t seed, std::string_view kernel, std::uint32_t index) {
  // FNV-1a of the name, mixed with the run's seed and the index by SplitMix64's finaliser.
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (char ch : kernel) h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ull;
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1) + h;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace stepmap::conformance
