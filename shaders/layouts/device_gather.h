#ifndef STEPMAP_LAYOUTS_DEVICE_GATHER_H
#define STEPMAP_LAYOUTS_DEVICE_GATHER_H
#include "prelude.h"

// device_gather.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/device_gather.*) names them by the same ids. The table is a uniform texel
// buffer of R32_UINT texels, the result a storage buffer of one uint per invocation.
#define STEPMAP_DEVICE_GATHER_BINDING_TABLE 0
#define STEPMAP_DEVICE_GATHER_BINDING_RESULT 1
#define STEPMAP_DEVICE_GATHER_BINDINGS 2
#define STEPMAP_DEVICE_GATHER_CONST_WORKGROUP 0
#define STEPMAP_DEVICE_GATHER_CONSTANTS 1

// Independent chains of fetches per invocation (two uvec4s in the shader): enough fetches in
// flight to cover a gather's latency. Fetch k of an invocation belongs to chain k % CHAINS.
//  - chain c of invocation i starts at s = fmix32((i * CHAINS + c) * START_MULTIPLIER + seed),
//    fmix32 being MurmurHash3's finaliser (h ^= h >> 16; h *= 0x85EBCA6B; h ^= h >> 13;
//    h *= 0xC2B2AE35; h ^= h >> 16);
//  - each of its fetches reads w = table[(s * N) >> 32] (the high word of the 64-bit product, so
//    always below the table's N words) and moves on to s = (s ^ w) * STEP_MULTIPLIER, so the next
//    index depends on the word just fetched;
//  - the invocation's result is the XOR of its chains' final states.
// All arithmetic is on 32-bit unsigned integers, modulo 2^32.
#define STEPMAP_DEVICE_GATHER_CHAINS 8
#define STEPMAP_DEVICE_GATHER_START_MULTIPLIER 0x9E3779B9u
#define STEPMAP_DEVICE_GATHER_STEP_MULTIPLIER 0x2545F491u

STEPMAP_LAYOUT_NAMESPACE_BEGIN

// Push constants of device_gather.comp: the gather-peak kernel.
struct DeviceGatherPush {
  uvec4 size;  // invocations, fetches per invocation, table words (N), seed
};

STEPMAP_LAYOUT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::layouts::DeviceGatherPush) == 16);
#endif

#endif
