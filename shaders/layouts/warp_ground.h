#ifndef STEPMAP_LAYOUTS_WARP_GROUND_H
#define STEPMAP_LAYOUTS_WARP_GROUND_H
#include "prelude.h"

// warp_ground.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/warp_ground.*) names them by the same ids.
#define STEPMAP_WARP_GROUND_BINDING_IMAGE 0
#define STEPMAP_WARP_GROUND_BINDING_MOSAIC 1
#define STEPMAP_WARP_GROUND_BINDING_LAST_SEEN 2
#define STEPMAP_WARP_GROUND_BINDING_OCCLUDERS 3
#define STEPMAP_WARP_GROUND_BINDING_CLASS_Y_TABLE 4
#define STEPMAP_WARP_GROUND_BINDING_CLASS_LAYER 5
#define STEPMAP_WARP_GROUND_BINDING_CLASS_UV_TABLE 6
#define STEPMAP_WARP_GROUND_BINDINGS 7
#define STEPMAP_WARP_GROUND_CONST_GROUP_X 0
#define STEPMAP_WARP_GROUND_CONST_GROUP_Y 1
#define STEPMAP_WARP_GROUND_CONST_RATIONAL 2
#define STEPMAP_WARP_GROUND_CONST_CLASSIFY 3
#define STEPMAP_WARP_GROUND_CONST_RGBX 4
#define STEPMAP_WARP_GROUND_CONSTANTS 5

STEPMAP_LAYOUT_NAMESPACE_BEGIN

// Push constants of warp_ground.comp (128 bytes: Vulkan's guaranteed minimum). The shader covers
// kWarpGroundCellsPerInvocation consecutive cells of a row per invocation.
struct WarpGroundPush {
  // Rows of the 3x3 map from a cell's index (i, j, 1) to its centre in camera coordinates
  // (x_c, y_c, z_c): the floor homography [r1 r2 t] of T_cam_world times the grid's affine map.
  // .w of row 0 is the squared fold radius (cells at or beyond it are not projected).
  vec4 cell_to_cam_row0;
  vec4 cell_to_cam_row1;
  vec4 cell_to_cam_row2;
  vec4 intrinsics;    // fx, fy, cx, cy
  vec4 distortion_a;  // k1, k2, p1, p2
  vec4 distortion_b;  // k3, k4, k5, k6
  uvec4 grid_size;    // grid width, grid height [cells], unused, row pitch of the layers [cells]
  uvec4 frame;        // frame index stamped into last_seen, image width, image height [px], unused
};

STEPMAP_LAYOUT_NAMESPACE_END

#ifdef __cplusplus
namespace stepmap::layouts {
inline constexpr std::uint32_t kWarpGroundCellsPerInvocation = 4;
}
static_assert(sizeof(stepmap::layouts::WarpGroundPush) == 128);
static_assert(offsetof(stepmap::layouts::WarpGroundPush, cell_to_cam_row0) == 0);
static_assert(offsetof(stepmap::layouts::WarpGroundPush, cell_to_cam_row1) == 16);
static_assert(offsetof(stepmap::layouts::WarpGroundPush, cell_to_cam_row2) == 32);
static_assert(offsetof(stepmap::layouts::WarpGroundPush, intrinsics) == 48);
static_assert(offsetof(stepmap::layouts::WarpGroundPush, distortion_a) == 64);
static_assert(offsetof(stepmap::layouts::WarpGroundPush, distortion_b) == 80);
static_assert(offsetof(stepmap::layouts::WarpGroundPush, grid_size) == 96);
static_assert(offsetof(stepmap::layouts::WarpGroundPush, frame) == 112);
#endif

#endif
