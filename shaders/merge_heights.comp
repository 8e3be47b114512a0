#version 450
// Merge of a frame's height grid (maxima, ordered-uint or float bits by path, and counts from
// scatter_max_heights) into
// the global height map (float metres, NaN = unknown), with count and last-seen layers. Cells the
// frame observed take the frame's value, so an obstacle that moved away disappears once its old
// cells are seen again; with the cumulative option they keep the maximum instead. Unobserved
// cells are untouched. Same meaning as reference/merge_heights.cpp.
#extension GL_GOOGLE_include_directive : require
#include "layouts/height_map.h"

layout(local_size_x_id = STEPMAP_MERGE_HEIGHTS_CONST_WORKGROUP, local_size_y = 1, local_size_z = 1) in;

// Four cells per invocation, each layer moved as one uvec4 (the layers are padded to a multiple
// of 4 cells): on llvmpipe a storage-buffer access is a per-lane loop, and a 16-byte access costs
// what a 4-byte one does. Heights travel as bits, so NaN (unknown) is kept exactly.
layout(std430, set = 0, binding = STEPMAP_MERGE_HEIGHTS_BINDING_FRAME_HEIGHTS) readonly buffer FrameHeights { uvec4 frame_heights[]; };
layout(std430, set = 0, binding = STEPMAP_MERGE_HEIGHTS_BINDING_FRAME_COUNTS) readonly buffer FrameCounts { uvec4 frame_counts[]; };
layout(std430, set = 0, binding = STEPMAP_MERGE_HEIGHTS_BINDING_HEIGHTS) buffer Heights { uvec4 heights[]; };
layout(std430, set = 0, binding = STEPMAP_MERGE_HEIGHTS_BINDING_COUNTS) buffer Counts { uvec4 counts[]; };
layout(std430, set = 0, binding = STEPMAP_MERGE_HEIGHTS_BINDING_LAST_SEEN) buffer LastSeen { uvec4 last_seen[]; };

layout(push_constant) uniform Push { MergeHeightsPush p; };

float decode(uint e) {
  return uintBitsToFloat((e & 0x80000000u) != 0u ? (e & 0x7FFFFFFFu) : ~e);
}

void main() {
  const uint q = gl_GlobalInvocationID.x;
  if (q * 4u >= p.size.x) return;
  // Padding cells have a count of 0 (the frame grid is cleared whole), so they are never merged.
  const uvec4 n = frame_counts[q];
  if (n == uvec4(0u)) return;
  const uvec4 frame = frame_heights[q];
  uvec4 height = heights[q], count = counts[q], seen = last_seen[q];
  for (int k = 0; k < 4; ++k) {
    if (n[k] == 0u) continue;
    const float h = p.size.w != 0u ? uintBitsToFloat(frame[k]) : decode(frame[k]);
    const float old = uintBitsToFloat(height[k]);
    // isnan(old): the first observation of the cell takes the new value in both modes.
    height[k] = floatBitsToUint((p.size.z != 0u && !isnan(old)) ? max(old, h) : h);
    count[k] += n[k];
    seen[k] = p.size.y;
  }
  heights[q] = height;
  counts[q] = count;
  last_seen[q] = seen;
}
