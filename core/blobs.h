#pragma once
// Connected components of an obstacle mask on a grid, with their moments (paper 000, section
// III-C: each obstacle's blob, its centroid, area, axes and orientation). 8-connectivity; labels
// 1, 2, ... in raster order of each component's first cell (row 0 first, then by column), so
// any two implementations agree exactly (DESIGN.md). This runs on the CPU: docs/kernels.md,
// "The camera path's mask kernels", says why (the figures are in docs/PERFORMANCE.md).
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/core/grid_spec.h"

namespace stepmap {

// Labels per cell (0 = background) of a width x height mask (non-zero = set); `count` gets the
// number of components.
std::vector<std::uint32_t> label_components(std::span<const std::uint32_t> mask,
                                            std::uint32_t width, std::uint32_t height,
                                            std::uint32_t& count);

struct Blob {
  std::uint32_t label = 0;
  std::size_t cells = 0;
  double area = 0;                        // [m^2]
  double cx = 0, cy = 0;                  // centroid [m]
  double major_axis = 0, minor_axis = 0;  // side lengths of the rectangle with its moments [m]
  // Major axis heading [rad], in (-pi/2, pi/2], from the moments; for a near-square blob
  // (major/minor variance < 1.2), the heading of a side of its minimum-area rectangle.
  double orientation = 0;
  std::uint32_t i0 = 0, j0 = 0, i1 = 0, j1 = 0;  // bounding box [cells], inclusive
  int colour_class = -1;  // the most common class among its cells (segment layer), -1 if none
};

// Moments of each labelled component on `grid` (cell centres; a rectangle of side L filled at
// cell centres has variance (L^2 - res^2) / 12 along it). `segment`, when given, names each
// blob's colour class (values 2 + k, STEPMAP_SEGMENT_CLASS0 + k in shaders/layouts/camera_path.h).
std::vector<Blob> blob_moments(std::span<const std::uint32_t> labels, std::uint32_t count,
                               const GridSpec& grid, std::span<const std::uint32_t> segment = {});

// A run of set cells in one row: cells [x0, x1) of row y, and its component's label.
struct MaskRun {
  std::uint32_t y = 0, x0 = 0, x1 = 0, label = 0;
};

// The same labelling as label_components, of a mask packed 32 cells a word (bit b of word w of
// row y is cell (32 w + b, y), (width + 31) / 32 words a row, bits past the width ignored), as
// runs in raster order: its cost goes with the mask's words and runs, not its cells, so an
// obstacle mask that is mostly floor labels in a fraction of a cell-wise pass. A `words` span
// shorter than the mask gives no runs and count 0.
std::vector<MaskRun> label_packed_runs(std::span<const std::uint32_t> words, std::uint32_t width,
                                       std::uint32_t height, std::uint32_t& count);

// The label image of `runs` (0 where no run is), width x height.
std::vector<std::uint32_t> labels_from_runs(std::span<const MaskRun> runs, std::uint32_t width,
                                            std::uint32_t height);

// blob_moments over runs: the same blobs as over their label image (the sums are taken a run at
// a time, in closed form, so they agree to rounding).
std::vector<Blob> blob_moments(std::span<const MaskRun> runs, std::uint32_t count,
                               const GridSpec& grid, std::span<const std::uint32_t> segment = {});

}  // namespace stepmap
