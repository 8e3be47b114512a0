#version 450
// Merge of a frame's height grid (maxima, ordered-uint or float bits by path, and counts from
// scatter_max_heights) into
// the global height map (float metres, NaN = unknown), with count and last-seen layers. Cells the
// frame observed take the frame's value, so an obstacle that moved away disappears once its old
// cells are seen again; with the cumulative option they keep the maximum instead. Unobserved
// cells are untouched. Same meaning as reference/height_map_ops.cpp.
#extension GL_GOOGLE_include_directive : require
#include "layouts/height_map.h"

layout(local_size_x_id = 0, local_size_y = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = 0) readonly buffer FrameHeights { uint frame_heights[]; };
layout(std430, set = 0, binding = 1) readonly buffer FrameCounts { uint frame_counts[]; };
layout(std430, set = 0, binding = 2) buffer Heights { float heights[]; };
layout(std430, set = 0, binding = 3) buffer Counts { uint counts[]; };
layout(std430, set = 0, binding = 4) buffer LastSeen { uint last_seen[]; };

layout(push_constant) uniform Push { MergeHeightsPush p; };

float decode(uint e) {
  return uintBitsToFloat((e & 0x80000000u) != 0u ? (e & 0x7FFFFFFFu) : ~e);
}

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= p.size.x) return;
  const uint n = frame_counts[i];
  if (n == 0u) return;
  const float h = p.size.w != 0u ? uintBitsToFloat(frame_heights[i]) : decode(frame_heights[i]);
  const float old = heights[i];
  // isnan(old): the first observation of the cell takes the new value in both modes.
  heights[i] = (p.size.z != 0u && !isnan(old)) ? max(old, h) : h;
  counts[i] = counts[i] + n;
  last_seen[i] = p.size.y;
}
