#ifndef STEPMAP_LAYOUTS_CAMERA_PATH_H
#define STEPMAP_LAYOUTS_CAMERA_PATH_H
#include "prelude.h"

// segment_floor.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/segment_floor.*) names them by the same ids.
#define STEPMAP_SEGMENT_FLOOR_BINDING_CLASS_LAYER 0
#define STEPMAP_SEGMENT_FLOOR_BINDING_BOXES 1
#define STEPMAP_SEGMENT_FLOOR_BINDING_SEGMENT 2
#define STEPMAP_SEGMENT_FLOOR_BINDING_MASK 3
#define STEPMAP_SEGMENT_FLOOR_BINDING_SEEN 4
#define STEPMAP_SEGMENT_FLOOR_BINDINGS 5
#define STEPMAP_SEGMENT_FLOOR_CONST_GROUP_X 0
#define STEPMAP_SEGMENT_FLOOR_CONST_GROUP_Y 1
#define STEPMAP_SEGMENT_FLOOR_CONSTANTS 2

// morph_mask.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/morph_mask.*) names them by the same ids.
#define STEPMAP_MORPH_MASK_BINDING_SOURCE 0
#define STEPMAP_MORPH_MASK_BINDING_DESTINATION 1
#define STEPMAP_MORPH_MASK_BINDING_SEEN 2
#define STEPMAP_MORPH_MASK_BINDING_OCCUPANCY 3
#define STEPMAP_MORPH_MASK_BINDINGS 4
#define STEPMAP_MORPH_MASK_CONST_GROUP_X 0
#define STEPMAP_MORPH_MASK_CONST_GROUP_Y 1
#define STEPMAP_MORPH_MASK_CONSTANTS 2

// occupancy_from_mask.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/occupancy_from_mask.*) names them by the same ids.
#define STEPMAP_OCCUPANCY_BINDING_MASK 0
#define STEPMAP_OCCUPANCY_BINDING_SEEN 1
#define STEPMAP_OCCUPANCY_BINDING_COVER 2
#define STEPMAP_OCCUPANCY_BINDING_OCCUPANCY 3
#define STEPMAP_OCCUPANCY_BINDINGS 4
#define STEPMAP_OCCUPANCY_CONST_GROUP_X 0
#define STEPMAP_OCCUPANCY_CONST_GROUP_Y 1
#define STEPMAP_OCCUPANCY_CONSTANTS 2

STEPMAP_LAYOUT_NAMESPACE_BEGIN

// The segment layer's values, per mosaic cell.
#define STEPMAP_SEGMENT_UNSEEN 0u
#define STEPMAP_SEGMENT_FLOOR 1u
#define STEPMAP_SEGMENT_CLASS0 2u  // colour class k is STEPMAP_SEGMENT_CLASS0 + k

// The most colour classes segment_floor.comp takes (core/colour_classes.h's kMaxColourClasses):
// one bit each in a byte of its class table.
#define STEPMAP_MAX_COLOUR_CLASSES 8

// warp_ground.comp's class tables, a byte an entry: in the Y table, bit k of byte y is set when
// class k's Y range holds y; in the UV table, bit k of byte 256 u + v when its U range holds u
// and its V range v. A colour's classes are the AND of two lookups, the first is its lowest set
// bit. (Two lookups, not one a channel: on llvmpipe each is a gather a cell.)
#define STEPMAP_CLASS_Y_TABLE_BYTES 256
#define STEPMAP_CLASS_UV_TABLE_BYTES 65536

// The mosaic's class layer (and the segment layer, laid out alike): a byte a cell, rows padded to
// a multiple of 32 cells, so 32 cells of a row are two 16-byte texels. Its row in 32-bit words:
#define STEPMAP_CLASS_LAYER_ROW_WORDS(width) ((((width) + 31u) / 32u) * 8u)

// Push constants of segment_floor.comp: the mosaic's class layer to the segment layer and the
// packed obstacle and seen layers.
struct SegmentFloorPush {
  vec4 grid;   // x0, y0 [m], resolution [m], unused
  uvec4 size;  // grid width, grid height [cells], unused x2
  uvec4 body;  // robot boxes in the Boxes buffer (their floor cells are never obstacles), mask
               // words per row, unused x2
};

// Push constants of morph_mask.comp: one pass of the opening (the erosion, then the dilation)
// of the obstacle mask, packed 32 cells a word, with a rectangular structuring element.
struct MorphMaskPush {
  uvec4 size;  // grid width, grid height [cells], element width [cells, 1..63],
               // pass: 0 erode, 1 dilate
  uvec4 rows;  // mask words per row, element height [cells, 1..63], whether the dilation writes
               // the occupancy grid (the mosaic's own grid), unused
};

// Push constants of occupancy_from_mask.comp: the mask and the seen layer to an occupancy
// grid of any resolution (which mosaic cells each occupancy cell gathers is in its Cover buffer).
struct OccupancyPush {
  uvec4 size;  // mosaic width, height, occupancy width, height [cells]
};

STEPMAP_LAYOUT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::layouts::SegmentFloorPush) == 48);
static_assert(sizeof(stepmap::layouts::MorphMaskPush) == 32);
static_assert(sizeof(stepmap::layouts::OccupancyPush) == 16);
#endif

#endif
