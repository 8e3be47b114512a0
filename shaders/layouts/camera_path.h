#ifndef STEPMAP_LAYOUTS_CAMERA_PATH_H
#define STEPMAP_LAYOUTS_CAMERA_PATH_H
#include "prelude.h"

STEPMAP_LAYOUT_NAMESPACE_BEGIN

// The segment layer's values, per mosaic cell.
#define STEPMAP_SEGMENT_UNSEEN 0u
#define STEPMAP_SEGMENT_FLOOR 1u
#define STEPMAP_SEGMENT_CLASS0 2u  // colour class k is STEPMAP_SEGMENT_CLASS0 + k

// Push constants of segment_floor.comp: mosaic colours to the segment layer.
struct SegmentFloorPush {
  vec4 grid;   // x0, y0 [m], resolution [m], unused
  uvec4 size;  // grid width, grid height [cells], mosaic row pitch [cells], colour classes
  uvec4 body;  // robot boxes in the Boxes buffer (their floor cells are never obstacles), unused x3
};

// One colour class in segment_floor.comp's Classes buffer: inclusive YUV bounds, packed
// y | u << 8 | v << 16.
struct ColourClassGpu {
  uvec4 bounds;  // lo, hi, unused, unused
};

// Push constants of morph_mask.comp: the packing of the obstacle mask (32 cells a word), or one
// separable pass of its opening (erode, then dilate) with a rectangular structuring element.
struct MorphMaskPush {
  uvec4 size;    // grid width, grid height [cells], element size along the pass [cells, 1..63],
                 // pass: 0 erode along x, 1 erode along y, 2 dilate along x, 3 dilate along y
  uvec4 source;  // 1: pack the segment layer (obstacle = value >= CLASS0), 0: a pass on words;
                 // words per row; unused x2
};

// Push constants of occupancy_from_mask.comp: the mask and the segment layer to an occupancy
// grid of any resolution (which mosaic cells each occupancy cell gathers is in its Cover buffer).
struct OccupancyPush {
  uvec4 size;  // mosaic width, height, occupancy width, height [cells]
};

STEPMAP_LAYOUT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::layouts::SegmentFloorPush) == 48);
static_assert(sizeof(stepmap::layouts::ColourClassGpu) == 16);
static_assert(sizeof(stepmap::layouts::MorphMaskPush) == 32);
static_assert(sizeof(stepmap::layouts::OccupancyPush) == 16);
#endif

#endif
