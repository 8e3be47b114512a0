#pragma once
// Records one frame's work — uploads, several dispatches, downloads — into one command buffer with
// the barriers between them, submits it once and waits. GPU time per dispatch comes from
// timestamp queries when the queue has them. One frame is in flight at a time: host writes into
// mapped memory happen when `upload` is called, which is safe because the previous submit has
// been waited for. A frame can also be discarded unsubmitted: none of its recorded work runs, so
// whatever a stage refused mid-frame leaves every device buffer as it was.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/runtime/frame_stats.h"
#include "stepmap/runtime/handle.h"

namespace stepmap::vk {

class Context;
class ComputePipeline;
class StorageBuffer;

class FrameRecorder {
 public:
  static Result<FrameRecorder> create(const Context& ctx, std::uint32_t max_dispatches = 32);

  Status begin();
  // Puts `bytes` at the start of `dst`: a memcpy into mapped device memory, or into its staging
  // buffer plus a recorded transfer copy.
  Status upload(StorageBuffer& dst, std::span<const std::byte> bytes);
  // The same for `size` bytes that `write` puts into the host span it is given (mapped device
  // memory or the staging buffer): for uploads that convert as they copy.
  Status upload_with(StorageBuffer& dst, std::size_t size,
                     const std::function<void(std::span<std::byte>)>& write);
  // Records a dispatch; refuses group counts beyond the device's limits (lavapipe would run them
  // silently, a real GPU may not).
  Status dispatch(const ComputePipeline& pipeline, VkDescriptorSet set,
                  std::span<const std::byte> push_constants, std::uint32_t groups_x,
                  std::uint32_t groups_y = 1, std::uint32_t groups_z = 1);
  // Sets every 32-bit word of `dst` to `value` on the device (vkCmdFillBuffer).
  Status fill(StorageBuffer& dst, std::uint32_t value);
  // Makes the whole of `src` readable through src.host_bytes() once submit_and_wait returns.
  Status download(StorageBuffer& src);
  // A failure before the frame is known to have run undoes as discard() does; after a wait that
  // failed, begin() refuses (the frame may still be running).
  Result<FrameStats> submit_and_wait(std::uint64_t timeout_ns = 10'000'000'000ull);
  // Ends the frame without submitting it: nothing recorded since begin() runs, and the undo
  // actions registered with on_discard run instead. Host writes already made into mapped
  // memory by upload stay (they are inputs, read only by the discarded work). Safe to call when
  // no frame is being recorded.
  void discard();
  // Registers what to undo on the host when this frame is discarded (say, a kernel's "uploaded"
  // flag for a copy that will now never run); forgotten when the frame is submitted.
  void on_discard(std::function<void()> undo);

  bool recording() const { return recording_; }

 private:
  enum class Stage { None, Transfer, Compute };
  void barrier_to(Stage next);

  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  // Every submit is waited for before the next begin() and before destruction, so nothing these
  // own can be in flight when they are destroyed.
  DeviceHandle<VkCommandPool> pool_;  // frees cmd_
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  DeviceHandle<VkFence> fence_;
  DeviceHandle<VkQueryPool> queries_;
  std::uint32_t max_dispatches_ = 0;
  std::uint64_t timestamp_mask_ = 0;
  double timestamp_period_ns_ = 0.0;
  std::uint32_t max_groups_[3] = {0, 0, 0};

  bool recording_ = false;
  bool lost_ = false;  // a submitted frame did not finish: the command buffer may be in use
  Stage last_stage_ = Stage::None;
  std::vector<std::function<void()>> undo_;
  FrameStats stats_{};
};

}  // namespace stepmap::vk
