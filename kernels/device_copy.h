#pragma once
// Host wrapper of shaders/device_copy.comp: a copy of N 32-bit words from one device storage
// buffer to another, as 16-byte blocks where it can. It exists to measure the device: the rate
// at which a kernel reads and writes device memory, which the benchmarks compare the map
// kernels with. Same meaning as reference/device_copy.h. Records into the caller's
// FrameRecorder; the buffers are the caller's and must outlive the kernel.
#include <cstdint>

#include "stepmap/base/result.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/shaders/layouts/device_copy.h"

namespace stepmap::kernels {

// Invocations per workgroup: 8 llvmpipe lanes x 8; any GPU's warp or wave divides it.
inline constexpr std::uint32_t kDeviceCopyWorkgroup = 64;

class DeviceCopyKernel {
 public:
  // Copies the first `words` 32-bit words of `src` to the start of `dst` (1 <= words < 2^32;
  // both buffers hold that many words rounded up to whole 16-byte blocks, which the shader
  // addresses). Where the device caps the workgroup count below one
  // invocation per 16-byte block, each invocation moves several.
  static Result<DeviceCopyKernel> create(const vk::Context& ctx, const vk::StorageBuffer& src,
                                         const vk::StorageBuffer& dst, std::uint64_t words);
  Status record(vk::FrameRecorder& frame);

  std::uint64_t words() const { return words_; }
  std::uint64_t bytes() const { return words_ * 4; }

 private:
  DeviceCopyKernel() = default;
  std::uint64_t words_ = 0;
  std::uint32_t groups_ = 0;
  vk::ComputePipeline pipeline_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace stepmap::kernels
