#pragma once
// What one submitted frame cost: the GPU time of each dispatch (from timestamp queries, when the
// queue has them) and the bytes that crossed between host and device. Plain data with no Vulkan
// type, so the mapping API can hand it out without exposing the runtime.
#include <cstdint>
#include <string>
#include <vector>

namespace stepmap::vk {

struct DispatchTiming {
  std::string label;
  double gpu_ms = 0.0;
};

struct FrameStats {
  std::vector<DispatchTiming> dispatches;  // empty gpu times when the queue has no timestamps
  bool has_gpu_times = false;
  double gpu_ms = 0.0;                      // first dispatch start to last dispatch end
  std::uint64_t bytes_host_to_device = 0;   // what the host wrote for the device this frame
  std::uint64_t bytes_device_to_host = 0;   // what came back
  std::uint64_t bytes_through_staging = 0;  // of both, what went through transfer copies
  std::uint32_t transfer_copies = 0;
};

}  // namespace stepmap::vk
