#pragma once
// Conformance of shaders/merge_heights.comp (a frame's height grid into the global height map)
// and shaders/median_heights.comp (the unknown-aware median the planner reads) against
// reference/merge_heights and reference/median_heights: two frames of random points over part of
// a random grid (so some cells stay unknown, with single-cell holes inside the observed region),
// merged by replacement, then by replacement or cumulative maximum, then filtered in a 3x3 or
// 5x5 window. Tolerance: bit-exact heights, counts and frame stamps, NaN where the reference has
// NaN; the median on the kernel's own merged map.
#include <cstdint>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/conformance/prng.h"
#include "stepmap/conformance/suite.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/kernels/scatter_max_heights.h"
#include "stepmap/reference/depth_points.h"

namespace stepmap::conformance {

struct HeightCase {
  GridSpec grid;
  std::vector<std::vector<reference::Point4>> frames;  // frame k has index k + 1
  bool cumulative = false;  // the last frame merges by cumulative maximum
  std::uint32_t radius = 1, min_known = 5;
  kernels::ScatterRequest request = kernels::ScatterRequest::Portable;
};

HeightCase random_height_case(Prng& rng, std::uint32_t points_per_frame);

struct HeightOutput {
  std::vector<float> heights, filtered;
  std::vector<std::uint32_t> counts, last_seen;
};

// Scatter, merge and median on the device, with the case's atomic path forced.
Result<HeightOutput> run_height_kernels(vk::Context& ctx, const HeightCase& c);

std::vector<Measure> merge_heights_measures(const HeightCase& c, const HeightOutput& out);
std::vector<Measure> median_heights_measures(const HeightCase& c, const HeightOutput& out);

void put_height_case(CaseFile& file, const HeightCase& c);
Result<HeightCase> get_height_case(const CaseFile& file);

CaseResult merge_heights_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult merge_heights_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);
CaseResult median_heights_generated(vk::Context& ctx, std::uint64_t seed,
                                    const RunOptions& options);
CaseResult median_heights_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);

}  // namespace stepmap::conformance
