#version 450
// Scatter-max of world points into a per-frame height grid (paper 000, section IV: the maximum
// height per cell), with a count layer; the atomic paths and their exactness are in
// scatter_cell.glsl. The native path (STEPMAP_NATIVE_FLOAT_MAX) is built as its own module and
// used only where the device reports VK_EXT_shader_atomic_float2's
// shaderBufferFloat32AtomicMinMax. NaN is rejected by the point stage; -0 is folded to +0 (add_point).
// Same meaning as reference/scatter_max_heights.cpp.
#extension GL_GOOGLE_include_directive : require
#ifdef STEPMAP_NATIVE_FLOAT_MAX
#extension GL_EXT_shader_atomic_float2 : require
#endif
#include "layouts/depth_points.h"

layout(local_size_x_id = STEPMAP_SCATTER_MAX_CONST_WORKGROUP, local_size_y = 1, local_size_z = 1) in;

// The points are read through a uniform texel buffer (R32G32B32A32_SFLOAT): a SIMD gather on
// llvmpipe, where a storage-buffer load is a per-lane loop, most of this kernel's time on a
// Kinect frame (docs/PERFORMANCE.md, "depth_path and depth_stage").
layout(set = 0, binding = STEPMAP_SCATTER_MAX_BINDING_POINTS) uniform samplerBuffer points;
#ifdef STEPMAP_NATIVE_FLOAT_MAX
layout(std430, set = 0, binding = STEPMAP_SCATTER_MAX_BINDING_HEIGHTS) buffer Heights { float heights[]; };
#else
layout(std430, set = 0, binding = STEPMAP_SCATTER_MAX_BINDING_HEIGHTS) buffer Heights { uint heights[]; };
#endif
layout(std430, set = 0, binding = STEPMAP_SCATTER_MAX_BINDING_COUNTS) buffer Counts { uint counts[]; };

layout(push_constant) uniform Push { ScatterMaxPush p; };

#include "scatter_cell.glsl"

// Each invocation takes kRun consecutive points (pixels along an image row, which fall in the
// same cell two or three at a time at 1 cm) and combines each run of one cell before its atomics.
layout(constant_id = STEPMAP_SCATTER_MAX_CONST_RUN) const uint kRun = 4u;

void main() {
  const uint first = gl_GlobalInvocationID.x * kRun;
  Run run = kNoRun;
  for (uint k = 0u; k < kRun; ++k) {
    const uint i = first + k;
    if (i >= p.size.z) break;
    const vec4 q = texelFetch(points, int(i));
    add_point(run, q.w == 0.0 ? -1 : grid_cell(q.xyz, p.grid, p.size.xy), q.z);
  }
  end_run(run);
}
