#ifndef STEPMAP_LAYOUTS_HEIGHT_MAP_H
#define STEPMAP_LAYOUTS_HEIGHT_MAP_H
#include "prelude.h"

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
