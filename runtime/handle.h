#pragma once
// DeviceHandle<T>: owns one Vulkan object created from a VkDevice and destroys it with the matching
// vkDestroy*/vkFree* call. Move-only. Objects that own several handles list them as members in
// creation order, so the language destroys them in reverse. Every object a handle takes and
// destroys is counted (runtime/live_objects.h).
#include <vulkan/vulkan.h>

#include <utility>

#include "stepmap/runtime/live_objects.h"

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
  // Where a vkCreate* call writes the new handle (any previous one is destroyed first), as
  // `vkCreateX(..., h.out())`: the slot lives to the end of that call's expression, and counts
  // the object if the call made one.
  class Slot {
   public:
    explicit Slot(DeviceHandle& h) : h_(h) {}
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    ~Slot() {
      if (h_.handle_ != VK_NULL_HANDLE) detail::count_device_object(+1);
    }
    operator T*() { return &h_.handle_; }  // NOLINT(google-explicit-constructor)

   private:
    DeviceHandle& h_;
  };
  Slot out() {
    reset();
    return Slot(*this);
  }
  void reset() {
    if (handle_ != VK_NULL_HANDLE) {
      if (destroy_) destroy_(device_, handle_, nullptr);
      detail::count_device_object(-1);
    }
    handle_ = VK_NULL_HANDLE;
  }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  T handle_ = VK_NULL_HANDLE;
  Destroy destroy_ = nullptr;
};

}  // namespace stepmap::vk
