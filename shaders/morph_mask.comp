#version 450
// One separable pass of the opening of the obstacle mask (paper 000, section III-C: erosion
// removes specks of noise, dilation restores the obstacles' extent) with a rectangular
// structuring element: a minimum (erode) or maximum (dilate) over `size` cells along x or y,
// anchored at size / 2 as OpenCV anchors it. Cells outside the grid are left out of the window,
// as OpenCV's default border does (they neither erode nor dilate). The first pass reads the
// segment layer (obstacle = a colour class). Same meaning as reference/camera_path.cpp.
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"

layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = 0) readonly buffer Source { uint source[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Destination { uint destination[]; };

layout(push_constant) uniform Push { MorphMaskPush p; };

uint obstacle(uint index) {
  const uint v = source[index];
  return p.source.x != 0u ? (v >= STEPMAP_SEGMENT_CLASS0 ? 1u : 0u) : v;
}

void main() {
  const uvec2 cell = gl_GlobalInvocationID.xy;
  const uint w = p.size.x, h = p.size.y;
  if (cell.x >= w || cell.y >= h) return;
  const bool along_x = (p.size.w & 1u) == 0u;
  const bool dilate = p.size.w >= 2u;
  const int anchor = int(p.size.z / 2u);
  const int first = -anchor, last = int(p.size.z) - 1 - anchor;
  const int at = along_x ? int(cell.x) : int(cell.y);
  const int extent = along_x ? int(w) : int(h);
  uint result = dilate ? 0u : 1u;
  for (int d = first; d <= last; ++d) {
    const int k = at + d;
    if (k < 0 || k >= extent) continue;  // outside the grid: neither erodes nor dilates
    const uint index = along_x ? cell.y * w + uint(k) : uint(k) * w + cell.x;
    const uint v = obstacle(index);
    result = dilate ? max(result, v) : min(result, v);
  }
  destination[cell.y * w + cell.x] = result;
}
