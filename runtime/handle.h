#pragma once
// DeviceHandle<T>: owns one Vulkan object created from a VkDevice and destroys it with the matching
// vkDestroy*/vkFree* call. Move-only. Objects that own several handles list them as members in
// creation order, so the language destroys them in reverse.
#include <vulkan/vulkan.h>

#include <utility>

namespace stepmap::vk {

template <class T>
class DeviceHandle {
 public:
  using Destroy = void (*)(VkDevice, T, const VkAllocationCallbacks*);

  DeviceHandle() = default;
  DeviceHandle(VkDevice device, Destroy destroy) : device_(device), destroy_(destroy) {}
  DeviceHandle(DeviceHandle&& o) noexcept
      : device_(o.device_),
        handle_(std::exchange(o.handle_, VK_NULL_HANDLE)),
        destroy_(o.destroy_) {}
  DeviceHandle& operator=(DeviceHandle&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = o.device_;
      handle_ = std::exchange(o.handle_, VK_NULL_HANDLE);
      destroy_ = o.destroy_;
    }
    return *this;
  }
  DeviceHandle(const DeviceHandle&) = delete;
  DeviceHandle& operator=(const DeviceHandle&) = delete;
  ~DeviceHandle() { reset(); }

  T get() const { return handle_; }
  explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }
  // Where a vkCreate* call writes the new handle (any previous one is destroyed first).
  T* out() {
    reset();
    return &handle_;
  }
  void reset() {
    if (handle_ != VK_NULL_HANDLE && destroy_) destroy_(device_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  T handle_ = VK_NULL_HANDLE;
  Destroy destroy_ = nullptr;
};

}  // namespace stepmap::vk
