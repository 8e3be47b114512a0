#pragma once
// Conformance of the camera path after the warp: shaders/segment_floor.comp, morph_mask.comp and
// occupancy_from_mask.comp against reference/segment_floor, morph_mask and occupancy_from_mask,
// on random mosaics (blobs of the classes' colours, floor-like noise, never-seen holes), colour
// classes (now and then one whose box holds another's), robot boxes standing on the grid,
// structuring elements up to 63 cells and occupancy grids at coarser, finer, offset and the
// mosaic's own resolution. The chain runs as mapping/camera_path.cpp assembles it; each kernel is
// judged on its own input as the device left it (the opening on the kernel's segment layer, the
// occupancy on the kernel's mask).
//
// Tolerances: the segment layer, the opened mask and the occupancy grid are exact (integer
// arithmetic, and the occupancy cover computed once on the host), except segment cells whose
// centre lies within 1e-4 m of a robot box's edge: the kernel tests the footprint in float, the
// reference in double (float's 6e-8 relative error on coordinates of a few metres is 1e-6 m). At
// most 2 such cells a case.
#include <cstdint>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/conformance/prng.h"
#include "stepmap/conformance/suite.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/robot_body.h"

namespace stepmap::conformance {

inline constexpr double kSegmentBodyBand = 1e-4;  // m
inline constexpr double kSegmentMaxExcused = 2;

struct CameraCase {
  GridSpec grid;  // the mosaic's
  std::vector<ColourClass> classes;
  std::vector<std::uint32_t> rgba, seen;  // mosaic layers, kernels::mosaic_row_pitch a row
  std::vector<BodyBox> body;
  std::uint32_t open_x = 3, open_y = 3;
  float body_margin = 0.03f;
  GridSpec occupancy;  // the occupancy grid (the mosaic's own grid: written by the dilation)
};

CameraCase random_camera_case(Prng& rng, bool occupancy_on_mosaic_grid);

struct CameraOutput {
  std::vector<std::uint32_t> segment, mask, occupancy;  // a value a cell, grid order
};

Result<CameraOutput> run_camera_kernels(vk::Context& ctx, const CameraCase& c);

std::vector<Measure> segment_floor_measures(const CameraCase& c, const CameraOutput& out);
std::vector<Measure> morph_mask_measures(const CameraCase& c, const CameraOutput& out);
std::vector<Measure> occupancy_from_mask_measures(const CameraCase& c, const CameraOutput& out);

CaseResult segment_floor_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult segment_floor_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);
CaseResult morph_mask_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult morph_mask_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);
CaseResult occupancy_from_mask_generated(vk::Context& ctx, std::uint64_t seed,
                                         const RunOptions& options);
CaseResult occupancy_from_mask_replay(vk::Context& ctx, const CaseFile& file,
                                      const RunOptions& options);

}  // namespace stepmap::conformance
