#version 450
// The occupancy grid at any resolution from the opened obstacle mask and the seen cells, both
// packed 32 cells a word on the mosaic's grid (paper 000: the grid the planner reads). An
// occupancy cell gathers the mosaic cells of its column and row ranges (core/grid_spec.h's
// cell_cover, computed on the host): occupied (100) if any is an obstacle, free (0) if any was
// seen, else unknown (255, written as -1 in map files). The grid is written a byte a cell, rows
// padded to a multiple of 4 cells (a quarter of what 4-byte cells would bring back to the host).
// Same meaning as reference/occupancy_from_mask.cpp (its segment layer's seen cells
// are the Seen layer here).
//
// One invocation takes four occupancy cells of a row (one word of the output), and tests a range
// of columns a word at a time: a cell at the mosaic's own resolution is one word of each layer,
// not one word a cell.
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"

layout(local_size_x_id = STEPMAP_OCCUPANCY_CONST_GROUP_X, local_size_y_id = STEPMAP_OCCUPANCY_CONST_GROUP_Y, local_size_z = 1) in;

layout(std430, set = 0, binding = STEPMAP_OCCUPANCY_BINDING_MASK) readonly buffer Mask { uint mask[]; };
layout(std430, set = 0, binding = STEPMAP_OCCUPANCY_BINDING_SEEN) readonly buffer Seen { uint seen_bits[]; };
layout(std430, set = 0, binding = STEPMAP_OCCUPANCY_BINDING_COVER) readonly buffer Cover { ivec2 cover[]; };  // columns, rows
layout(std430, set = 0, binding = STEPMAP_OCCUPANCY_BINDING_OCCUPANCY) writeonly buffer Occupancy { uint occupancy4[]; };

layout(push_constant) uniform Push { OccupancyPush p; };

// Bits first .. last (0 .. 31, first <= last) set.
uint bit_range(uint first, uint last) {
  const uint upper = last >= 31u ? 0xFFFFFFFFu : (1u << (last + 1u)) - 1u;
  return upper & ~((1u << first) - 1u);
}

// The bits of mask word `wi` that a cell gathering columns xs (empty when xs.x > xs.y) takes.
uint columns_in_word(ivec2 xs, uint wi) {
  if (xs.x > xs.y || wi < uint(xs.x) / 32u || wi > uint(xs.y) / 32u) return 0u;
  const uint lo = wi == uint(xs.x) / 32u ? uint(xs.x) & 31u : 0u;
  const uint hi = wi == uint(xs.y) / 32u ? uint(xs.y) & 31u : 31u;
  return bit_range(lo, hi);
}

uint cell_value(bool occupied, bool seen) { return occupied ? 100u : (seen ? 0u : 255u); }

void main() {
  const uint q = gl_GlobalInvocationID.x, x0 = q * 4u;
  const uint y = gl_GlobalInvocationID.y;
  const uint width = p.size.z;
  if (x0 >= width || y >= p.size.w) return;
  const ivec2 ys = cover[width + y];
  const uint words = (p.size.x + 31u) / 32u;
  // The four cells' column ranges (past the grid's edge: empty), and the words they span
  // together: each word of a row is read once for all four.
  const ivec2 none = ivec2(1, 0);
  const ivec2 xs0 = cover[x0];
  const ivec2 xs1 = x0 + 1u < width ? cover[x0 + 1u] : none;
  const ivec2 xs2 = x0 + 2u < width ? cover[x0 + 2u] : none;
  const ivec2 xs3 = x0 + 3u < width ? cover[x0 + 3u] : none;
  int lo = 1 << 30, hi = -1;
  if (xs0.x <= xs0.y) { lo = min(lo, xs0.x); hi = max(hi, xs0.y); }
  if (xs1.x <= xs1.y) { lo = min(lo, xs1.x); hi = max(hi, xs1.y); }
  if (xs2.x <= xs2.y) { lo = min(lo, xs2.x); hi = max(hi, xs2.y); }
  if (xs3.x <= xs3.y) { lo = min(lo, xs3.x); hi = max(hi, xs3.y); }
  bvec4 occupied = bvec4(false), seen = bvec4(false);
  if (lo <= hi) {
    for (int j = ys.x; j <= ys.y; ++j) {
      for (uint wi = uint(lo) / 32u; wi <= uint(hi) / 32u; ++wi) {
        const uint index = uint(j) * words + wi;
        const uint m = mask[index], s = seen_bits[index];
        const uvec4 take = uvec4(columns_in_word(xs0, wi), columns_in_word(xs1, wi),
                                 columns_in_word(xs2, wi), columns_in_word(xs3, wi));
        occupied = bvec4(uvec4(occupied) | uvec4(notEqual(take & m, uvec4(0u))));
        seen = bvec4(uvec4(seen) | uvec4(notEqual(take & s, uvec4(0u))));
      }
    }
  }
  occupancy4[y * ((width + 3u) / 4u) + q] =
      cell_value(occupied.x, seen.x) | (cell_value(occupied.y, seen.y) << 8u) |
      (cell_value(occupied.z, seen.z) << 16u) | (cell_value(occupied.w, seen.w) << 24u);
}
