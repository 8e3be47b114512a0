#pragma once
// RAII owners for buffers. A Buffer is one VkBuffer with its own allocation (stepmap has a handful
// of long-lived buffers per map, so a sub-allocator would buy nothing). A StorageBuffer is what
// kernels bind: device memory, plus a staging buffer when that memory cannot be mapped (discrete
// GPUs) or when staging is forced (tests on lavapipe).
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/runtime/capabilities.h"
#include "stepmap/runtime/handle.h"

namespace stepmap::vk {

class Context;

class Buffer {
 public:
  static Result<Buffer> create(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                               MemoryUse use);

  VkBuffer handle() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  bool host_mappable() const { return mapped_ != nullptr && buffer_; }
  void* mapped() const { return buffer_ ? mapped_ : nullptr; }
  std::uint32_t memory_type() const { return memory_type_; }

 private:
  // Memory first: members are destroyed in reverse, so the buffer goes before its memory (which
  // unmaps implicitly when freed).
  DeviceHandle<VkDeviceMemory> memory_;
  DeviceHandle<VkBuffer> buffer_;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
  std::uint32_t memory_type_ = 0;
};

// A typed view of a buffer, for texel-buffer bindings.
class BufferView {
 public:
  static Result<BufferView> create(const Context& ctx, VkBuffer buffer, VkFormat format,
                                   VkDeviceSize bytes);
  VkBufferView handle() const { return view_.get(); }

 private:
  DeviceHandle<VkBufferView> view_;
};

enum class HostAccess { None, Write, Read, ReadWrite };

class StorageBuffer {
 public:
  // `extra_usage` adds usages such as VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT.
  static Result<StorageBuffer> create(const Context& ctx, VkDeviceSize size, HostAccess access,
                                      VkBufferUsageFlags extra_usage = 0);

  VkBuffer handle() const { return device_.handle(); }
  VkDeviceSize size() const { return device_.size(); }
  VkBufferUsageFlags usage() const { return usage_; }
  bool staged() const { return staging_.has_value(); }

  // Where the host writes bytes destined for the device buffer, or reads what came back: the
  // device memory itself when it is mappable, otherwise the staging buffer (the FrameRecorder
  // records the copy between the two).
  std::span<std::byte> host_bytes();
  // The first `n` 32-bit words of host_bytes(), copied (after a download).
  std::vector<std::uint32_t> read_words(std::size_t n);
  VkBuffer staging_handle() const { return staging_ ? staging_->handle() : VK_NULL_HANDLE; }

 private:
  Buffer device_;
  std::optional<Buffer> staging_;
  VkBufferUsageFlags usage_ = 0;
};

}  // namespace stepmap::vk
