#ifndef STEPMAP_LAYOUTS_DEVICE_COPY_H
#define STEPMAP_LAYOUTS_DEVICE_COPY_H
#include "prelude.h"

// device_copy.comp: its bindings (set 0) and its specialization constants, by id; the host
// wrapper (kernels/device_copy.*) names them by the same ids.
#define STEPMAP_DEVICE_COPY_BINDING_SOURCE 0
#define STEPMAP_DEVICE_COPY_BINDING_DESTINATION 1
#define STEPMAP_DEVICE_COPY_BINDINGS 2
#define STEPMAP_DEVICE_COPY_CONST_WORKGROUP 0
#define STEPMAP_DEVICE_COPY_CONSTANTS 1

STEPMAP_LAYOUT_NAMESPACE_BEGIN

// Push constants of device_copy.comp: words from the source buffer to the destination buffer.
struct DeviceCopyPush {
  uvec4 size;  // 32-bit words to copy, invocations in the dispatch (the stride of each one's
               // walk over the 16-byte blocks), unused, unused
};

STEPMAP_LAYOUT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(stepmap::layouts::DeviceCopyPush) == 16);
#endif

#endif
