#version 450
// The height map's median filter, aware of unknown cells (after grid_map's MedianFillFilter): a
// known cell takes the median of the known cells in its (2r+1)^2 window; an unknown cell is
// filled with that median when at least `min known` neighbours are known (small holes), and
// stays unknown otherwise. Cells outside the grid do not count. The median of an even count is
// the lower middle value, so the result is one of the inputs and both implementations agree
// exactly. Same meaning as reference/median_heights.cpp.
#extension GL_GOOGLE_include_directive : require
#include "layouts/height_map.h"

layout(local_size_x_id = STEPMAP_MEDIAN_HEIGHTS_CONST_GROUP_X, local_size_y_id = STEPMAP_MEDIAN_HEIGHTS_CONST_GROUP_Y, local_size_z = 1) in;

layout(std430, set = 0, binding = STEPMAP_MEDIAN_HEIGHTS_BINDING_SOURCE) readonly buffer Source { float source[]; };
layout(std430, set = 0, binding = STEPMAP_MEDIAN_HEIGHTS_BINDING_TARGET) writeonly buffer Target { float target[]; };

layout(push_constant) uniform Push { MedianHeightsPush p; };

void main() {
  const uint x = gl_GlobalInvocationID.x, y = gl_GlobalInvocationID.y;
  const uint w = p.size.x, h = p.size.y;
  if (x >= w || y >= h) return;
  const int r = int(p.size.z);
  float v[25];
  uint n = 0u;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const int xx = int(x) + dx, yy = int(y) + dy;
      if (xx < 0 || yy < 0 || xx >= int(w) || yy >= int(h)) continue;
      const float s = source[uint(yy) * w + uint(xx)];
      if (isnan(s)) continue;
      // Insertion into the sorted prefix (at most 25 values).
      uint k = n;
      while (k > 0u && v[k - 1u] > s) {
        v[k] = v[k - 1u];
        --k;
      }
      v[k] = s;
      ++n;
    }
  }
  const uint i = y * w + x;
  const bool known = !isnan(source[i]);
  target[i] = (n > 0u && (known || n >= p.size.w)) ? v[(n - 1u) / 2u] : uintBitsToFloat(0x7FC00000u);
}
