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

layout(std430, set = 0, binding = 0) readonly buffer Points { vec4 points[]; };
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

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= p.size.z) return;
  const vec4 q = points[i];
  if (q.w == 0.0) return;
  // floor() of the cell coordinate, then a range check in float before any conversion, so points
  // far off the grid cannot wrap into it.
  const float fx = floor((q.x - p.grid.x) * p.grid.z);
  const float fy = floor((q.y - p.grid.y) * p.grid.z);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < float(p.size.x) && fy < float(p.size.y))) return;
  const uint cell = uint(fy) * p.size.x + uint(fx);
  const float h = q.z == 0.0 ? 0.0 : q.z;  // -0 -> +0
#ifdef STEPMAP_NATIVE_FLOAT_MAX
  atomicMax(heights[cell], h);
#else
  atomicMax(heights[cell], ordered(h));
#endif
  atomicAdd(counts[cell], 1u);
}
