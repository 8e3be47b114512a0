#pragma once
// How many Vulkan objects this process holds right now: device objects (buffers, memory, views,
// pipelines and their layouts, shader modules, descriptor pools, command pools, fences, query
// pools: everything a DeviceHandle owns), logical devices and instances. Counted where the
// runtime creates and destroys them, across threads. For soak runs and leak checks: a process
// that maps frames for ever keeps them flat after its set-up. No Vulkan type, so tools that only
// read the counts need no Vulkan header.
#include <cstdint>

namespace stepmap::vk {

struct LiveVulkanObjects {
  std::int64_t device_objects = 0;
  std::int64_t devices = 0;
  std::int64_t instances = 0;
};

LiveVulkanObjects live_vulkan_objects();

namespace detail {
// The runtime's own bookkeeping: +1 when it created an object, -1 when it destroyed one.
void count_device_object(int delta);
void count_device(int delta);
void count_instance(int delta);
}  // namespace detail

}  // namespace stepmap::vk
