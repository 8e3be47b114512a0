#pragma once
// Host wrapper of shaders/device_fma.comp: the compute-peak kernel. Each invocation runs a fixed
// number of iterations of STEPMAP_DEVICE_FMA_CHAINS independent fused multiply-adds and writes
// the sum of its accumulators (one float) into a result buffer of this kernel's own. It exists
// to measure the device: the rate of FMAs a kernel gets, which the benchmarks compare the map
// kernels with. Same meaning as reference/device_fma.h, to rounding (the shader's comment says
// why). Records into the caller's FrameRecorder.
#include <cstdint>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/shaders/layouts/device_fma.h"

namespace stepmap::kernels {

// Invocations per workgroup: 8 llvmpipe lanes x 8; any GPU's warp or wave divides it.
inline constexpr std::uint32_t kDeviceFmaWorkgroup = 64;

// The FMAs one invocation runs: one per accumulator per iteration. The final sum's 7 additions
// are not counted.
inline constexpr std::uint64_t fma_per_invocation(std::uint32_t iterations) {
  return std::uint64_t{STEPMAP_DEVICE_FMA_CHAINS} * iterations;
}

// What each invocation computes: accumulator j of invocation i starts at
// float(i * STEPMAP_DEVICE_FMA_CHAINS + j) * seed_scale, then `iterations` times a = fma(a, m, c).
struct FmaParams {
  std::uint32_t iterations = 256;
  float m = 0.75f;
  float c = 0.25f;
  float seed_scale = 1.0f / 1048576.0f;
};

class DeviceFmaKernel {
 public:
  // A kernel of `invocations` invocations (at least 1, within the device's workgroup count).
  static Result<DeviceFmaKernel> create(const vk::Context& ctx, std::uint32_t invocations);
  Status record(vk::FrameRecorder& frame, const FmaParams& params);
  Status record_download(vk::FrameRecorder& frame) { return frame.download(result_); }
  // One float per invocation, valid after a download.
  std::vector<float> read();

  std::uint32_t invocations() const { return invocations_; }

 private:
  DeviceFmaKernel() = default;
  std::uint32_t invocations_ = 0;
  vk::ComputePipeline pipeline_;
  vk::StorageBuffer result_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace stepmap::kernels
