#version 450
// Copy of N 32-bit words from one storage buffer to another, device memory to device memory: the
// kernel behind the benchmarks' copy bandwidth (bench/bench_device.cpp), the rate at which a
// kernel reads and writes device memory. Each invocation walks the 16-byte blocks q, q + stride,
// ... (stride: the invocations of the dispatch, which may be fewer than the blocks where the
// device caps the workgroup count), moving each as one uvec4; when N is not a multiple of 4, the
// last block's words inside the copy are moved one by one, and no word past N is touched.
// Same meaning as reference/device_copy.cpp.
#extension GL_GOOGLE_include_directive : require
#include "layouts/device_copy.h"

layout(local_size_x_id = STEPMAP_DEVICE_COPY_CONST_WORKGROUP, local_size_y = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = STEPMAP_DEVICE_COPY_BINDING_SOURCE) readonly buffer Source { uvec4 source[]; };
layout(std430, set = 0, binding = STEPMAP_DEVICE_COPY_BINDING_DESTINATION) writeonly buffer Destination { uvec4 destination[]; };

layout(push_constant) uniform Push { DeviceCopyPush p; };

void main() {
  const uint words = p.size.x;
  const uint stride = p.size.y;
  const uint blocks = words / 4u;
  for (uint q = gl_GlobalInvocationID.x; q < blocks; q += stride) destination[q] = source[q];
  const uint rest = words - blocks * 4u;
  if (rest != 0u && gl_GlobalInvocationID.x == 0u) {
    for (uint k = 0u; k < rest; ++k) destination[blocks][k] = source[blocks][k];
  }
}
