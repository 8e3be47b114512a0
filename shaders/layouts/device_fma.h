#ifndef STEPMAP_LAYOUTS_DEVICE_FMA_H
#define STEPMAP_LAYOUTS_DEVICE_FMA_H
#include "prelude.h"

// device_fma.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/device_fma.*) names them by the same ids.
#define STEPMAP_DEVICE_FMA_BINDING_RESULT 0
#define STEPMAP_DEVICE_FMA_BINDINGS 1
#define STEPMAP_DEVICE_FMA_CONST_WORKGROUP 0
#define STEPMAP_DEVICE_FMA_CONSTANTS 1

// Independent accumulators per invocation (two vec4s in the shader): one fused multiply-add each
// per iteration, enough independent chains to cover an FMA unit's latency. Accumulator j of
// invocation i starts at float(i * STEPMAP_DEVICE_FMA_CHAINS + j) * seed scale, and the
// invocation's result is their sum, in the order ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7)).
#define STEPMAP_DEVICE_FMA_CHAINS 8

STEPMAP_LAYOUT_NAMESPACE_BEGIN

// Push constants of device_fma.comp: the compute-peak kernel.
struct DeviceFmaPush {
  uvec4 size;  // invocations, iterations, unused, unused
  vec4 coeff;  // m, c (each iteration: a = fma(a, m, c)), seed scale, unused
};

STEPMAP_LAYOUT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::layouts::DeviceFmaPush) == 32);
static_assert(offsetof(stepmap::layouts::DeviceFmaPush, coeff) == 16);
#endif

#endif
