#pragma once
// Conformance of shaders/depth_points.comp (range pixels to world points, float32) against
// reference/depth_points (double), and of shaders/scatter_max_heights.comp on the kernel's own
// points against reference/scatter_max_heights, on random range frames: independent random
// ranges (every slope, every jump) and surfaces seen by a sensor, with every kind of bad pixel,
// random filters, offsets and robot boxes.
//
// Tolerances, and why:
//  * Points: within 1e-6 * (1 + |t|_1 + 3 d |ray|_inf) metres per coordinate: the kernel works in
//    float (a product and a 3-term dot product, possibly fused), the oracle in double; a few
//    float ulps of the magnitudes involved.
//  * Validity: identical, except pixels whose double-precision surface slope lies within 2e-3 of
//    the steep threshold (the kernel computes the slope in float from differences of neighbouring
//    points: relative error about 1e-7 * |p| / |t|, <= 1e-4 at 640 px) and points within 1e-4 m
//    of a robot box's face (30x the point tolerance, plus the transform's own rounding); at most
//    1 in 200 pixels (+1) may be excused. An invalid pixel is all zero.
//  * The fused scatter (the point kernel scattering into the grid itself) gives the same points
//    and the same grid as the separate dispatch, bit for bit.
//  * Scatter-max: bit-exact heights and counts (the ordered encoding makes atomicMax
//    order-independent; the native float path gives the same bits).
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/conformance/prng.h"
#include "stepmap/conformance/suite.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/depth_rays.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/kernels/depth_points.h"
#include "stepmap/kernels/scatter_max_heights.h"
#include "stepmap/reference/depth_points.h"

namespace stepmap::conformance {

inline constexpr double kDepthPointTolerance = 1e-6;  // times (1 + |t|_1 + 3 d |ray|_inf), m
inline constexpr double kDepthSteepBand = 2e-3;
inline constexpr double kDepthBodyBand = 1e-4;  // m

// Image sizes a generated case picks from: widths that take each row length of the point kernel
// (8: 160, 640; 4: 20; 2: 122; 1: 97, 33).
inline constexpr std::pair<std::uint32_t, std::uint32_t> kDepthCaseSizes[] = {
    {160, 124}, {97, 61}, {640, 480}, {33, 7}, {20, 11}, {122, 7}};

struct DepthCase {
  CameraModel camera;
  DepthKind kind = DepthKind::kRadial;
  std::vector<std::array<float, 4>> rays;
  std::vector<float> depth, offsets;
  Pose T_world_cam = Pose::Identity();
  float near = 0.3f, far = 7.5f;
  PointFilters filters;       // each on in half the cases
  bool surface = false;       // ranges of a smooth surface rather than independent random ones
  std::vector<BodyBox> body;  // the body filter's boxes, in a third of the cases
  GridSpec grid;
};

DepthCase random_depth_case(Prng& rng, std::uint32_t w, std::uint32_t h);

// Either atomic path of the scatter, forced, where the device has both (each is tested, not only
// the one Auto would take); the portable one where it has one, or with options.portable_only.
kernels::ScatterRequest draw_scatter_request(const vk::Context& ctx, Prng& rng,
                                             const RunOptions& options);

struct DepthOutput {
  std::vector<reference::Point4> points;
  std::vector<std::uint32_t> heights, counts;
  kernels::ScatterPath path = kernels::ScatterPath::OrderedUint;
};

// Kernels a run goes through instead of new ones (made for the case's camera and grid).
struct DepthKernels {
  kernels::DepthPointsKernel* points = nullptr;
  kernels::ScatterMaxKernel* scatter = nullptr;
};

// The point kernel and the scatter on `c` over poisoned buffers. `fused`: the point kernel
// scatters into the frame grid itself, with no scatter dispatch.
Result<DepthOutput> run_depth_kernels(vk::Context& ctx, const DepthCase& c,
                                      kernels::ScatterRequest request, bool fused,
                                      const DepthKernels* reuse = nullptr);

// The point kernel's measures: `unfused` and `fused` from run_depth_kernels.
std::vector<Measure> depth_points_measures(const DepthCase& c, const DepthOutput& unfused,
                                           const DepthOutput& fused);
// The scatter's measures, on the kernel's own points.
std::vector<Measure> scatter_max_measures(const DepthCase& c, const DepthOutput& out);

// The case's inputs and parameters as a file for `kernel` (depth_points or scatter_max_heights),
// no outputs.
CaseFile depth_case_file(const std::string& kernel, const DepthCase& c,
                         kernels::ScatterRequest request, std::uint64_t seed);

CaseResult depth_points_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult depth_points_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);
CaseResult scatter_max_heights_generated(vk::Context& ctx, std::uint64_t seed,
                                         const RunOptions& options);
CaseResult scatter_max_heights_replay(vk::Context& ctx, const CaseFile& file,
                                      const RunOptions& options);

}  // namespace stepmap::conformance
