#pragma once
// Conformance of shaders/warp_ground.comp (float32 on the device) against reference/warp_ground
// (double on the host), on random cameras, poses, images, grids and workgroup configurations.
//
// Tolerances, and why:
//  * Written mask: identical, except cells whose reference projection lies within 0.01 px of the
//    image border, within 1e-4 (relative) of the fold radius, or within 1e-6 m of the camera
//    plane. The kernel evaluates the cell -> camera map in float32 (24-bit mantissa): on grids up
//    to 1000 cells the normalised coordinates carry ~1e-6 relative error, which reaches ~1e-3 px
//    at these focal lengths and grows at grazing views; 0.01 px covers it with margin.
//  * Colour: on cells both wrote, |kernel - reference| <= 1 per channel on >= 99.9 % of them and
//    <= 2 everywhere. The images are random noise, the worst case for bilinear sampling: a
//    position error e moves the value by up to 2*255*e, so 1e-3 px gives 0.5 and rounding a
//    value that sits near .5 flips by one; the margin to 2 covers rare grazing cells where e
//    grows.
//  * Cells the kernel did not write must still hold the poison written before the run.
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/conformance/suite.h"
#include "stepmap/conformance/warp_cases.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/kernels/warp_ground.h"
#include "stepmap/reference/warp_ground.h"

namespace stepmap::conformance {

inline constexpr std::uint32_t kWarpPoisonRgba = 0xDEADBEEFu;
inline constexpr std::uint32_t kWarpPoisonStamp = 0xBADC0DE5u;
inline constexpr double kWarpBoundaryBandPx = 0.01;
inline constexpr int kWarpMaxChannelDiff = 2;
inline constexpr double kWarpOver1PerMille = 1.0;  // cells with |d| > 1, per 1000 written

// The grid sizes and workgroup configurations a generated case picks from (nullopt: the one the
// device's snapshot chooses).
inline constexpr std::pair<std::uint32_t, std::uint32_t> kWarpCaseSizes[] = {
    {7, 5}, {64, 64}, {100, 37}, {333, 250}, {400, 400}};
inline const std::optional<kernels::WarpGroundConfig> kWarpCaseConfigs[] = {
    std::nullopt, kernels::WarpGroundConfig{16, 4, kernels::WarpImageLayout::kRgb8},
    kernels::WarpGroundConfig{3, 5, kernels::WarpImageLayout::kRgbx8},
    kernels::WarpGroundConfig{32, 1, kernels::WarpImageLayout::kRgb8},
    kernels::WarpGroundConfig{8, 8, kernels::WarpImageLayout::kRgbx8}};

struct WarpComparison {
  std::size_t cells = 0, ref_written = 0, both_written = 0;
  std::size_t mask_excused = 0, mask_mismatch = 0, untouched_violations = 0;
  std::size_t diff_over_1 = 0;
  int max_diff = 0;
  std::size_t worst_cell = 0;
  std::uint32_t worst_kernel = 0, worst_reference = 0;
};

// Whether a cell's reference projection is close enough to a boundary of the written mask (the
// image border, the fold radius, the camera plane) for float32 to fall either way.
bool near_warp_boundary(const CameraModel& camera, const reference::FloorProjection& p,
                        double fold_r2);

// Compares what the kernel and the reference left after frame `frame`. With `check_untouched`,
// cells neither side wrote must agree exactly (both still hold the poison).
WarpComparison compare_warp(const WarpCase& c, const FloorMosaic& kernel, const FloorMosaic& ref,
                            std::uint32_t frame, bool check_untouched = true);
std::vector<Measure> warp_measures(const WarpComparison& r);

// Draws cases until one writes >= 30 % of its grid (the reference decides), so every case
// exercises a good part of the grid; nullopt after 200 draws.
std::optional<WarpCase> draw_warp_case(Prng& rng, std::uint32_t grid_w, std::uint32_t grid_h);

// The kernel on `c` over a poisoned mosaic, and what it left; the reference likewise.
Result<FloorMosaic> run_warp_kernel(vk::Context& ctx, const WarpCase& c, std::uint32_t frame,
                                    std::optional<kernels::WarpGroundConfig> config,
                                    vk::FrameStats* stats = nullptr);
Result<FloorMosaic> run_warp_reference(const WarpCase& c, std::uint32_t frame);

// The case's inputs and parameters as a file (no outputs): what a kept case starts from, and how
// recorded frames become cases.
CaseFile warp_ground_case_file(const WarpCase& c,
                               const std::optional<kernels::WarpGroundConfig>& config,
                               std::uint64_t seed);

CaseResult warp_ground_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult warp_ground_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);

}  // namespace stepmap::conformance
