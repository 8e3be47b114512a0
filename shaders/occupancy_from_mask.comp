#version 450
// The occupancy grid at any resolution from the opened obstacle mask and the segment layer on
// the mosaic's grid (paper 000: the grid the planner reads). An occupancy cell gathers the mosaic
// cells of its column and row ranges (core/grid_spec.h's cell_cover, computed on the host):
// occupied (100) if any is an obstacle, free (0) if any was seen, else unknown (255, written as
// -1 in map files). Same meaning as reference/camera_path.cpp.
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"

layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = 0) readonly buffer Mask { uint mask[]; };  // 32 cells a word
layout(std430, set = 0, binding = 1) readonly buffer Segment { uint segment[]; };
layout(std430, set = 0, binding = 2) readonly buffer Cover { ivec2 cover[]; };  // columns, rows
layout(std430, set = 0, binding = 3) writeonly buffer Occupancy { uint occupancy[]; };

layout(push_constant) uniform Push { OccupancyPush p; };

void main() {
  const uvec2 cell = gl_GlobalInvocationID.xy;
  if (cell.x >= p.size.z || cell.y >= p.size.w) return;
  const ivec2 xs = cover[cell.x];
  const ivec2 ys = cover[p.size.z + cell.y];
  const uint words = (p.size.x + 31u) / 32u;
  bool occupied = false, seen = false;
  for (int j = ys.x; j <= ys.y; ++j) {
    for (int i = xs.x; i <= xs.y; ++i) {
      const uint index = uint(j) * p.size.x + uint(i);
      occupied = occupied || ((mask[uint(j) * words + uint(i) / 32u] >> (uint(i) & 31u)) & 1u) != 0u;
      seen = seen || segment[index] != STEPMAP_SEGMENT_UNSEEN;
    }
  }
  occupancy[cell.y * p.size.z + cell.x] = occupied ? 100u : (seen ? 0u : 255u);
}
