#ifndef STEPMAP_LAYOUTS_DEPTH_POINTS_H
#define STEPMAP_LAYOUTS_DEPTH_POINTS_H
#include "prelude.h"

// depth_points.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/depth_points.*) names them by the same ids.
#define STEPMAP_DEPTH_POINTS_BINDING_DEPTH 0
#define STEPMAP_DEPTH_POINTS_BINDING_RAYS 1
#define STEPMAP_DEPTH_POINTS_BINDING_OFFSETS 2
#define STEPMAP_DEPTH_POINTS_BINDING_POINTS 3
#define STEPMAP_DEPTH_POINTS_BINDING_BOXES 4
#define STEPMAP_DEPTH_POINTS_BINDING_HEIGHTS 5
#define STEPMAP_DEPTH_POINTS_BINDING_COUNTS 6
#define STEPMAP_DEPTH_POINTS_BINDINGS 7
#define STEPMAP_DEPTH_POINTS_CONST_WORKGROUP 0
#define STEPMAP_DEPTH_POINTS_CONST_OFFSETS 1
#define STEPMAP_DEPTH_POINTS_CONST_FLYING 2
#define STEPMAP_DEPTH_POINTS_CONST_STEEP 3
#define STEPMAP_DEPTH_POINTS_CONST_BODY 4
#define STEPMAP_DEPTH_POINTS_CONST_ROW 5
#define STEPMAP_DEPTH_POINTS_CONST_SCATTER 6
#define STEPMAP_DEPTH_POINTS_CONSTANTS 7

// scatter_max_heights.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/scatter_max_heights.*) names them by the same ids.
#define STEPMAP_SCATTER_MAX_BINDING_POINTS 0
#define STEPMAP_SCATTER_MAX_BINDING_HEIGHTS 1
#define STEPMAP_SCATTER_MAX_BINDING_COUNTS 2
#define STEPMAP_SCATTER_MAX_BINDINGS 3
#define STEPMAP_SCATTER_MAX_CONST_WORKGROUP 0
#define STEPMAP_SCATTER_MAX_CONST_RUN 1
#define STEPMAP_SCATTER_MAX_CONSTANTS 2

STEPMAP_LAYOUT_NAMESPACE_BEGIN

// Push constants of depth_points.comp: validity, offset correction, backprojection through the
// per-pixel ray table and the transform into the world.
struct DepthPointsPush {
  vec4 world_row0;  // rows of T_world_cam: R | t
  vec4 world_row1;
  vec4 world_row2;
  vec4 limits;      // near, far [m] (the calibrated interval), flying-pixel jump (relative; 0 = off),
                    // cos(max surface slope) (0 = off: no point is steep)
  uvec4 size;       // pixels, whether an offset mask is applied (0/1), image width [px],
                    // body boxes in the Boxes buffer (0 = no body filter)
  vec4 grid;        // the fused scatter's grid: x0, y0 [m], 1 / resolution [1/m], unused
  uvec4 grid_size;  // its width, height [cells], scatter into it (0/1), unused
};

// One box of the robot's body in depth_points.comp's Boxes buffer: the world-to-box transform's
// rows and the half extents, the filter's margin included. Points inside any box are dropped.
struct BodyBoxGpu {
  vec4 box_row0;  // rows of T_box_world: R^T | -R^T t
  vec4 box_row1;
  vec4 box_row2;
  vec4 half_size;  // x, y, z half extents + margin [m], unused
};

// Push constants of scatter_max_heights.comp: points into the per-frame height grid.
struct ScatterMaxPush {
  vec4 grid;   // x0, y0 [m], 1 / resolution [1/m], unused
  uvec4 size;  // grid width, grid height [cells], points, unused
};

STEPMAP_LAYOUT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::layouts::DepthPointsPush) == 112);
static_assert(offsetof(stepmap::layouts::DepthPointsPush, grid) == 80);
static_assert(offsetof(stepmap::layouts::DepthPointsPush, grid_size) == 96);
static_assert(offsetof(stepmap::layouts::DepthPointsPush, world_row0) == 0);
static_assert(offsetof(stepmap::layouts::DepthPointsPush, limits) == 48);
static_assert(offsetof(stepmap::layouts::DepthPointsPush, size) == 64);
static_assert(sizeof(stepmap::layouts::ScatterMaxPush) == 32);
static_assert(sizeof(stepmap::layouts::BodyBoxGpu) == 64);
static_assert(offsetof(stepmap::layouts::ScatterMaxPush, size) == 16);
#endif

#endif
