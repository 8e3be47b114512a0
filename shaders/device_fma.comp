#version 450
// A compute-peak kernel: each invocation runs `iterations` rounds of STEPMAP_DEVICE_FMA_CHAINS
// (8) independent fused multiply-adds, a = fma(a, m, c) with m and c from the push constants, and
// writes one float, the sum of its accumulators, so no FMA is dead code and none can be folded
// when the shader is compiled. The rate of these FMAs is the arithmetic limit the benchmarks
// measure the kernels against (bench/bench_device.cpp). Accumulator j of invocation i starts at
// float(i * 8 + j) * seed scale (shaders/layouts/device_fma.h).
//
// Same meaning as reference/device_fma.cpp, to rounding: GLSL lets an implementation compute
// fma() as a multiply and an add rounded apart, and reorder the final sum.
#extension GL_GOOGLE_include_directive : require
#include "layouts/device_fma.h"

layout(local_size_x_id = STEPMAP_DEVICE_FMA_CONST_WORKGROUP, local_size_y = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = STEPMAP_DEVICE_FMA_BINDING_RESULT) writeonly buffer Result { float result[]; };

layout(push_constant) uniform Push { DeviceFmaPush p; };

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= p.size.x) return;
  const uvec4 first = uvec4(i * uint(STEPMAP_DEVICE_FMA_CHAINS)) + uvec4(0u, 1u, 2u, 3u);
  vec4 a = vec4(first) * p.coeff.z;
  vec4 b = vec4(first + 4u) * p.coeff.z;
  const vec4 m = vec4(p.coeff.x);
  const vec4 c = vec4(p.coeff.y);
  // Eight iterations a trip (the same FMAs in the same order per chain): fewer loop tests and
  // execution-mask updates per FMA, which on a CPU device cost as much as the FMAs themselves.
  const uint n = p.size.y;
  uint k = 0u;
  for (; k + 8u <= n; k += 8u) {
    for (int r = 0; r < 8; ++r) {  // a constant trip count: the compiler unrolls it
      a = fma(a, m, c);
      b = fma(b, m, c);
    }
  }
  for (; k < n; ++k) {
    a = fma(a, m, c);
    b = fma(b, m, c);
  }
  result[i] = ((a.x + a.y) + (a.z + a.w)) + ((b.x + b.y) + (b.z + b.w));
}
