#version 450
// A gather-peak kernel: each invocation runs `fetches` texel fetches from a uniform texel buffer
// of N R32_UINT words at pseudo-random, data-dependent indices, on STEPMAP_DEVICE_GATHER_CHAINS
// (8) independent chains (each fetch's index is derived from the word its chain fetched last),
// and writes one uint, the XOR of its chains' states, so no fetch is dead code and none can be
// hoisted or folded when the shader is compiled. The rate of these fetches is the gather limit
// the benchmarks measure the kernels against (bench/bench_device.cpp): the warp reads its image
// the same way (warp_ground.comp, a texel fetch per word; on llvmpipe a SIMD gather). Every index
// is below N, so no fetch is out of bounds. The chains' seeds and steps:
// shaders/layouts/device_gather.h.
//
// Same meaning as reference/device_gather.cpp, bit for bit (integer arithmetic only).
#extension GL_GOOGLE_include_directive : require
#include "layouts/device_gather.h"

layout(local_size_x_id = STEPMAP_DEVICE_GATHER_CONST_WORKGROUP, local_size_y = 1, local_size_z = 1) in;

layout(set = 0, binding = STEPMAP_DEVICE_GATHER_BINDING_TABLE) uniform usamplerBuffer table;
layout(std430, set = 0, binding = STEPMAP_DEVICE_GATHER_BINDING_RESULT) writeonly buffer Result { uint result[]; };

layout(push_constant) uniform Push { DeviceGatherPush p; };

// MurmurHash3's 32-bit finaliser, per lane: each chain's starting state.
uvec4 fmix32(uvec4 h) {
  h ^= h >> 16u;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13u;
  h *= 0xC2B2AE35u;
  h ^= h >> 16u;
  return h;
}

// One fetch on each of four chains: four independent texel fetches.
uvec4 step4(uvec4 s, uint words) {
  uvec4 index, low;
  umulExtended(s, uvec4(words), index, low);  // index = (s * N) >> 32, below N
  const uvec4 w = uvec4(texelFetch(table, int(index.x)).r, texelFetch(table, int(index.y)).r,
                        texelFetch(table, int(index.z)).r, texelFetch(table, int(index.w)).r);
  return (s ^ w) * STEPMAP_DEVICE_GATHER_STEP_MULTIPLIER;
}

// One fetch on one chain.
uint step1(uint s, uint words) {
  uint index, low;
  umulExtended(s, words, index, low);
  return (s ^ texelFetch(table, int(index)).r) * STEPMAP_DEVICE_GATHER_STEP_MULTIPLIER;
}

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= p.size.x) return;
  const uint n = p.size.y;
  const uint words = p.size.z;
  const uvec4 first = uvec4(i * uint(STEPMAP_DEVICE_GATHER_CHAINS)) + uvec4(0u, 1u, 2u, 3u);
  const uvec4 seed = uvec4(p.size.w);
  uvec4 a = fmix32(first * STEPMAP_DEVICE_GATHER_START_MULTIPLIER + seed);         // chains 0-3
  uvec4 b = fmix32((first + 4u) * STEPMAP_DEVICE_GATHER_START_MULTIPLIER + seed);  // chains 4-7
  // Fetch k goes to chain k % 8: whole rounds of the eight chains, then the first (n % 8).
  uint k = 0u;
  for (; k + 8u <= n; k += 8u) {
    a = step4(a, words);
    b = step4(b, words);
  }
  const uint rest = n - k;
  for (int c = 0; c < 4; ++c) {  // constant trip counts: the compiler unrolls them
    if (uint(c) < rest) a[c] = step1(a[c], words);
  }
  for (int c = 0; c < 4; ++c) {
    if (uint(c) + 4u < rest) b[c] = step1(b[c], words);
  }
  const uvec4 x = a ^ b;
  result[i] = (x.x ^ x.y) ^ (x.z ^ x.w);
}
