#version 450
// Scatter-max of world points into a per-frame height grid (paper 000, section IV: the maximum
// height per cell). Two paths with one meaning (reference/scatter_max_heights.cpp):
//  - portable (default): atomicMax on an order-preserving uint encoding of the float height, so
//    the result is bit-exact whatever the order the points arrive in. 0 means "no point": every
//    encoded height is above it.
//  - native (STEPMAP_NATIVE_FLOAT_MAX, built as its own module and used only where the device
//    reports VK_EXT_shader_atomic_float2's shaderBufferFloat32AtomicMinMax): atomicMax on the
//    float itself, over a grid cleared to -inf. The float maximum of a set is one of its members,
//    so this is bit-exact too, provided -0 and +0 never meet (IEEE leaves max(-0, +0) open).
// NaN is rejected by the point stage; -0 is folded to +0 here on both paths. A count layer gets
// one atomicAdd per point.
#extension GL_GOOGLE_include_directive : require
#ifdef STEPMAP_NATIVE_FLOAT_MAX
#extension GL_EXT_shader_atomic_float2 : require
#endif
#include "layouts/depth_points.h"

layout(local_size_x_id = 0, local_size_y = 1, local_size_z = 1) in;

// The points are read through a uniform texel buffer (R32G32B32A32_SFLOAT): a SIMD gather on
// llvmpipe, where a storage-buffer load is a per-lane loop (2.2 of the 3 ms this kernel took on
// a Kinect frame).
layout(set = 0, binding = 0) uniform samplerBuffer points;
#ifdef STEPMAP_NATIVE_FLOAT_MAX
layout(std430, set = 0, binding = 1) buffer Heights { float heights[]; };
#else
layout(std430, set = 0, binding = 1) buffer Heights { uint heights[]; };
#endif
layout(std430, set = 0, binding = 2) buffer Counts { uint counts[]; };

layout(push_constant) uniform Push { ScatterMaxPush p; };

uint ordered(float h) {
  const uint u = floatBitsToUint(h);
  return (u & 0x80000000u) != 0u ? ~u : (u | 0x80000000u);
}

// The cell of a point, or -1 when it is invalid or off the grid: floor() of the cell
// coordinate, then a range check in float before any conversion, so points far off the grid
// cannot wrap into it.
int cell_of(vec4 q) {
  if (q.w == 0.0) return -1;
  const float fx = floor((q.x - p.grid.x) * p.grid.z);
  const float fy = floor((q.y - p.grid.y) * p.grid.z);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < float(p.size.x) && fy < float(p.size.y))) return -1;
  return int(uint(fy) * p.size.x + uint(fx));
}

void flush(int cell, float h, uint n) {
  if (cell < 0) return;
#ifdef STEPMAP_NATIVE_FLOAT_MAX
  atomicMax(heights[cell], h);
#else
  atomicMax(heights[cell], ordered(h));
#endif
  atomicAdd(counts[cell], n);
}

// Each invocation takes kRun consecutive points (pixels along an image row, which fall in the
// same cell two or three at a time at 1 cm) and combines each run of one cell before its atomics:
// on llvmpipe every atomic is a per-lane compare-and-swap loop. max and a count are exact in any
// grouping, so the result is the same bits.
layout(constant_id = 1) const uint kRun = 4u;

void main() {
  const uint first = gl_GlobalInvocationID.x * kRun;
  int cell = -1;
  float h = 0.0;
  uint n = 0u;
  for (uint k = 0u; k < kRun; ++k) {
    const uint i = first + k;
    if (i >= p.size.z) break;
    const vec4 q = texelFetch(points, int(i));
    const int c = cell_of(q);
    if (c < 0) continue;
    const float z = q.z == 0.0 ? 0.0 : q.z;  // -0 -> +0
    if (c == cell) {
      h = max(h, z);
      ++n;
    } else {
      flush(cell, h, n);
      cell = c;
      h = z;
      n = 1u;
    }
  }
  flush(cell, h, n);
}
