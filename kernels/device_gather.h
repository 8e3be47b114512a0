#pragma once
// Host wrapper of shaders/device_gather.comp: the gather-peak kernel. Each invocation runs a given
// number of texel fetches from a table of N 32-bit words (a uniform texel buffer, R32_UINT) at
// pseudo-random indices, each derived from the word fetched before it on the same chain, and
// writes one uint into a result buffer of this kernel's own. It exists to measure the device: the
// rate of texel fetches at data-dependent indices a kernel gets (the warp reads its image so),
// which the benchmarks compare the map kernels with. Same meaning as reference/device_gather.h,
// bit for bit. Records into the caller's FrameRecorder; the table is the caller's (its contents
// are whatever the caller uploaded) and must outlive the kernel.
#include <cstdint>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/shaders/layouts/device_gather.h"

namespace stepmap::kernels {

// Invocations per workgroup: 8 llvmpipe lanes x 8; any GPU's warp or wave divides it.
inline constexpr std::uint32_t kDeviceGatherWorkgroup = 64;

class DeviceGatherKernel {
 public:
  // A kernel of `invocations` invocations (at least 1, within the device's workgroup count) over
  // the first `table_words` words of `table` (at least 1, within the device's texel-buffer
  // elements; `table` holds at least that many and was created with
  // VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT).
  static Result<DeviceGatherKernel> create(const vk::Context& ctx, const vk::StorageBuffer& table,
                                           std::uint32_t table_words, std::uint32_t invocations);
  // `fetches_per_invocation` texel fetches each (any count, 0 included), the chains seeded by
  // `seed` (shaders/layouts/device_gather.h).
  Status record(vk::FrameRecorder& frame, std::uint32_t fetches_per_invocation, std::uint32_t seed);
  Status record_download(vk::FrameRecorder& frame) { return frame.download(result_); }
  // One uint per invocation, valid after a download.
  std::vector<std::uint32_t> read();

  std::uint32_t invocations() const { return invocations_; }
  std::uint32_t table_words() const { return table_words_; }

 private:
  DeviceGatherKernel() = default;
  std::uint32_t invocations_ = 0;
  std::uint32_t table_words_ = 0;
  vk::ComputePipeline pipeline_;
  vk::BufferView table_view_;  // the table's words as R32_UINT texels, how the shader reads them
  vk::StorageBuffer result_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace stepmap::kernels
