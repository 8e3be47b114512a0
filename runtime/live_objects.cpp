#include "stepmap/runtime/live_objects.h"

#include <atomic>

namespace stepmap::vk {

namespace {

std::atomic<std::int64_t> g_device_objects{0}, g_devices{0}, g_instances{0};

}  // namespace

LiveVulkanObjects live_vulkan_objects() {
  return {g_device_objects.load(std::memory_order_relaxed),
          g_devices.load(std::memory_order_relaxed), g_instances.load(std::memory_order_relaxed)};
}

namespace detail {

void count_device_object(int delta) {
  g_device_objects.fetch_add(delta, std::memory_order_relaxed);
}
void count_device(int delta) {
  g_devices.fetch_add(delta, std::memory_order_relaxed);
}
void count_instance(int delta) {
  g_instances.fetch_add(delta, std::memory_order_relaxed);
}

}  // namespace detail

}  // namespace stepmap::vk
