#include "stepmap/runtime/buffer.h"

#include <cstring>

#include "stepmap/runtime/context.h"
#include "stepmap/runtime/vk_check.h"

namespace stepmap::vk {

Result<Buffer> Buffer::create(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage,
                              MemoryUse use) {
  if (size == 0) return make_error("buffer size must be positive");
  const VkDevice device = ctx.device();
  Buffer b;
  b.size_ = size;
  b.buffer_ = DeviceHandle<VkBuffer>(device, vkDestroyBuffer);
  b.memory_ = DeviceHandle<VkDeviceMemory>(device, vkFreeMemory);
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  STEPMAP_VK_TRY(vkCreateBuffer(device, &info, nullptr, b.buffer_.out()));

  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device, b.buffer_.get(), &req);
  auto choice = choose_memory_type(ctx.snapshot().memory_types, req.memoryTypeBits, use);
  if (!choice) return choice.error();
  b.memory_type_ = choice->type_index;

  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = choice->type_index;
  STEPMAP_VK_TRY(vkAllocateMemory(device, &alloc, nullptr, b.memory_.out()));
  STEPMAP_VK_TRY(vkBindBufferMemory(device, b.buffer_.get(), b.memory_.get(), 0));
  // A device buffer is mapped only when staging is not forced: forcing it must leave the host no
  // way to touch device memory but the transfer queue.
  const bool map = choice->host_mappable && !(use == MemoryUse::Device && ctx.force_staging());
  if (map) STEPMAP_VK_TRY(vkMapMemory(device, b.memory_.get(), 0, VK_WHOLE_SIZE, 0, &b.mapped_));
  return b;
}

Result<BufferView> BufferView::create(const Context& ctx, VkBuffer buffer, VkFormat format,
                                      VkDeviceSize bytes) {
  BufferView v;
  v.view_ = DeviceHandle<VkBufferView>(ctx.device(), vkDestroyBufferView);
  VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  info.buffer = buffer;
  info.format = format;
  info.offset = 0;
  info.range = bytes;
  STEPMAP_VK_TRY(vkCreateBufferView(ctx.device(), &info, nullptr, v.view_.out()));
  return v;
}

Result<StorageBuffer> StorageBuffer::create(const Context& ctx, VkDeviceSize size,
                                            HostAccess access, VkBufferUsageFlags extra_usage) {
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                   VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                   VK_BUFFER_USAGE_TRANSFER_DST_BIT | extra_usage;
  auto device = Buffer::create(ctx, size, usage, MemoryUse::Device);
  if (!device) return device.error();
  StorageBuffer sb;
  sb.device_ = std::move(device.value());
  sb.usage_ = usage;
  if (access != HostAccess::None && !sb.device_.host_mappable()) {
    const MemoryUse use = (access == HostAccess::Write) ? MemoryUse::Upload : MemoryUse::Readback;
    auto staging = Buffer::create(
        ctx, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, use);
    if (!staging) return staging.error();
    if (!staging->host_mappable()) return make_error("staging buffer memory is not host-mappable");
    sb.staging_ = std::move(staging.value());
  }
  return sb;
}

std::vector<std::uint32_t> StorageBuffer::read_words(std::size_t n) {
  std::vector<std::uint32_t> words(n);
  std::memcpy(words.data(), host_bytes().data(), n * sizeof(std::uint32_t));
  return words;
}

std::span<std::byte> StorageBuffer::host_bytes() {
  Buffer& b = staging_ ? *staging_ : device_;
  if (!b.host_mappable()) return {};
  return {static_cast<std::byte*>(b.mapped()), static_cast<std::size_t>(b.size())};
}

}  // namespace stepmap::vk
