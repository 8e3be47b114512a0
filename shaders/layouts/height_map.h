#ifndef STEPMAP_LAYOUTS_HEIGHT_MAP_H
#define STEPMAP_LAYOUTS_HEIGHT_MAP_H
#include "prelude.h"

// merge_heights.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/merge_heights.*) names them by the same ids.
#define STEPMAP_MERGE_HEIGHTS_BINDING_FRAME_HEIGHTS 0
#define STEPMAP_MERGE_HEIGHTS_BINDING_FRAME_COUNTS 1
#define STEPMAP_MERGE_HEIGHTS_BINDING_HEIGHTS 2
#define STEPMAP_MERGE_HEIGHTS_BINDING_COUNTS 3
#define STEPMAP_MERGE_HEIGHTS_BINDING_LAST_SEEN 4
#define STEPMAP_MERGE_HEIGHTS_BINDINGS 5
#define STEPMAP_MERGE_HEIGHTS_CONST_WORKGROUP 0
#define STEPMAP_MERGE_HEIGHTS_CONSTANTS 1

// median_heights.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/median_heights.*) names them by the same ids.
#define STEPMAP_MEDIAN_HEIGHTS_BINDING_SOURCE 0
#define STEPMAP_MEDIAN_HEIGHTS_BINDING_TARGET 1
#define STEPMAP_MEDIAN_HEIGHTS_BINDINGS 2
#define STEPMAP_MEDIAN_HEIGHTS_CONST_GROUP_X 0
#define STEPMAP_MEDIAN_HEIGHTS_CONST_GROUP_Y 1
#define STEPMAP_MEDIAN_HEIGHTS_CONSTANTS 2

STEPMAP_LAYOUT_NAMESPACE_BEGIN

// Push constants of merge_heights.comp: the per-frame grid into the global map.
struct MergeHeightsPush {
  uvec4 size;  // cells, frame index (for last_seen), cumulative max (1) or replace (0),
               // frame-grid encoding: ordered uint (0) or float (1, the native scatter path)
};

// Push constants of median_heights.comp: the unknown-aware median of the global map.
struct MedianHeightsPush {
  uvec4 size;  // grid width, grid height [cells], window radius (1: 3x3, 2: 5x5), min known to fill
};

STEPMAP_LAYOUT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::layouts::MergeHeightsPush) == 16);
static_assert(sizeof(stepmap::layouts::MedianHeightsPush) == 16);
#endif

#endif
