#include "stepmap/runtime/frame.h"

#include <cstring>

#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/context.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/runtime/vk_check.h"

namespace stepmap::vk {

Result<FrameRecorder> FrameRecorder::create(const Context& ctx, std::uint32_t max_dispatches) {
  FrameRecorder f;
  f.device_ = ctx.device();
  f.pool_ = DeviceHandle<VkCommandPool>(f.device_, vkDestroyCommandPool);
  f.fence_ = DeviceHandle<VkFence>(f.device_, vkDestroyFence);
  f.queries_ = DeviceHandle<VkQueryPool>(f.device_, vkDestroyQueryPool);
  f.queue_ = ctx.queue();
  f.max_dispatches_ = max_dispatches;
  const DeviceSnapshot& snap = ctx.snapshot();
  for (int i = 0; i < 3; ++i) f.max_groups_[i] = snap.max_workgroup_count[i];

  VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool_info.queueFamilyIndex = ctx.queue_family();
  STEPMAP_VK_TRY(vkCreateCommandPool(f.device_, &pool_info, nullptr, f.pool_.out()));

  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = f.pool_.get();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  STEPMAP_VK_TRY(vkAllocateCommandBuffers(f.device_, &alloc, &f.cmd_));

  VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  STEPMAP_VK_TRY(vkCreateFence(f.device_, &fence_info, nullptr, f.fence_.out()));

  if (snap.timestamp_valid_bits > 0 && max_dispatches > 0) {
    VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    q.queryType = VK_QUERY_TYPE_TIMESTAMP;
    q.queryCount = 2 * max_dispatches;
    STEPMAP_VK_TRY(vkCreateQueryPool(f.device_, &q, nullptr, f.queries_.out()));
    f.timestamp_mask_ =
        snap.timestamp_valid_bits >= 64 ? ~0ull : ((1ull << snap.timestamp_valid_bits) - 1);
    f.timestamp_period_ns_ = snap.timestamp_period_ns;
  }
  return f;
}

Status FrameRecorder::begin() {
  if (recording_) return make_error("FrameRecorder::begin: a frame is already being recorded");
  if (lost_)
    return make_error("FrameRecorder::begin: an earlier frame did not finish on the device");
  STEPMAP_VK_TRY(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  STEPMAP_VK_TRY(vkBeginCommandBuffer(cmd_, &info));
  if (queries_) vkCmdResetQueryPool(cmd_, queries_.get(), 0, 2 * max_dispatches_);
  recording_ = true;
  last_stage_ = Stage::None;
  stats_ = FrameStats{};
  undo_.clear();
  return ok_status();
}

void FrameRecorder::discard() {
  if (!recording_) return;
  recording_ = false;
  (void)vkResetCommandBuffer(cmd_, 0);
  for (auto it = undo_.rbegin(); it != undo_.rend(); ++it) (*it)();
  undo_.clear();
}

void FrameRecorder::on_discard(std::function<void()> undo) {
  if (recording_) undo_.push_back(std::move(undo));
}

void FrameRecorder::barrier_to(Stage next) {
  if (last_stage_ == Stage::None) return;  // host writes are made visible by the submit itself
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  const bool from_transfer = last_stage_ == Stage::Transfer;
  const bool to_transfer = next == Stage::Transfer;
  b.srcAccessMask = from_transfer ? VK_ACCESS_TRANSFER_WRITE_BIT : VK_ACCESS_SHADER_WRITE_BIT;
  b.dstAccessMask = to_transfer ? (VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT)
                                : (VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  vkCmdPipelineBarrier(
      cmd_, from_transfer ? VK_PIPELINE_STAGE_TRANSFER_BIT : VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
      to_transfer ? VK_PIPELINE_STAGE_TRANSFER_BIT : VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &b,
      0, nullptr, 0, nullptr);
}

Status FrameRecorder::upload(StorageBuffer& dst, std::span<const std::byte> bytes) {
  return upload_with(dst, bytes.size(), [&](std::span<std::byte> host) {
    if (!bytes.empty()) std::memcpy(host.data(), bytes.data(), bytes.size());
  });
}

Status FrameRecorder::upload_with(StorageBuffer& dst, std::size_t size,
                                  const std::function<void(std::span<std::byte>)>& write) {
  if (!recording_) return make_error("FrameRecorder::upload outside begin()/submit_and_wait()");
  if (size > dst.size()) {
    return make_error("upload of " + std::to_string(size) + " bytes into a buffer of " +
                      std::to_string(dst.size()));
  }
  std::span<std::byte> host = dst.host_bytes();
  if (host.size() < size) return make_error("upload: buffer has no host access");
  write(host.first(size));
  stats_.bytes_host_to_device += size;
  if (dst.staged() && size > 0) {
    barrier_to(Stage::Transfer);
    VkBufferCopy region{0, 0, size};
    vkCmdCopyBuffer(cmd_, dst.staging_handle(), dst.handle(), 1, &region);
    last_stage_ = Stage::Transfer;
    stats_.bytes_through_staging += size;
    ++stats_.transfer_copies;
  }
  return ok_status();
}

Status FrameRecorder::dispatch(const ComputePipeline& pipeline, VkDescriptorSet set,
                               std::span<const std::byte> push, std::uint32_t gx, std::uint32_t gy,
                               std::uint32_t gz) {
  if (!recording_) return make_error("FrameRecorder::dispatch outside begin()/submit_and_wait()");
  if (push.size() != pipeline.push_constant_bytes()) {
    return make_error(pipeline.name() + ": push constants of " + std::to_string(push.size()) +
                      " bytes, the pipeline layout has " +
                      std::to_string(pipeline.push_constant_bytes()));
  }
  if (gx == 0 || gy == 0 || gz == 0 || gx > max_groups_[0] || gy > max_groups_[1] ||
      gz > max_groups_[2]) {
    return make_error(pipeline.name() + ": dispatch of " + std::to_string(gx) + "x" +
                      std::to_string(gy) + "x" + std::to_string(gz) +
                      " workgroups is outside the device limit " + std::to_string(max_groups_[0]) +
                      "x" + std::to_string(max_groups_[1]) + "x" + std::to_string(max_groups_[2]));
  }
  const std::uint32_t slot = static_cast<std::uint32_t>(stats_.dispatches.size());
  if (slot >= max_dispatches_) {
    return make_error("FrameRecorder: more than " + std::to_string(max_dispatches_) +
                      " dispatches in one frame");
  }
  barrier_to(Stage::Compute);
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.handle());
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout(), 0, 1, &set, 0,
                          nullptr);
  if (!push.empty()) {
    vkCmdPushConstants(cmd_, pipeline.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                       static_cast<std::uint32_t>(push.size()), push.data());
  }
  if (queries_)
    vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries_.get(), 2 * slot);
  vkCmdDispatch(cmd_, gx, gy, gz);
  if (queries_)
    vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries_.get(), 2 * slot + 1);
  last_stage_ = Stage::Compute;
  stats_.dispatches.push_back({pipeline.name(), 0.0});
  return ok_status();
}

Status FrameRecorder::fill(StorageBuffer& dst, std::uint32_t value) {
  if (!recording_) return make_error("FrameRecorder::fill outside begin()/submit_and_wait()");
  barrier_to(Stage::Transfer);
  vkCmdFillBuffer(cmd_, dst.handle(), 0, VK_WHOLE_SIZE, value);
  last_stage_ = Stage::Transfer;
  return ok_status();
}

Status FrameRecorder::download(StorageBuffer& src) {
  if (!recording_) return make_error("FrameRecorder::download outside begin()/submit_and_wait()");
  if (src.host_bytes().empty()) return make_error("download: buffer has no host access");
  stats_.bytes_device_to_host += src.size();
  if (src.staged()) {
    barrier_to(Stage::Transfer);
    VkBufferCopy region{0, 0, src.size()};
    vkCmdCopyBuffer(cmd_, src.handle(), src.staging_handle(), 1, &region);
    last_stage_ = Stage::Transfer;
    stats_.bytes_through_staging += src.size();
    ++stats_.transfer_copies;
  }
  return ok_status();
}

Result<FrameStats> FrameRecorder::submit_and_wait(std::uint64_t timeout_ns) {
  if (!recording_) return make_error("FrameRecorder::submit_and_wait without begin()");
  recording_ = false;
  // Until the fence signals, the frame may not have run: a failure before then undoes as a
  // discard would.
  auto fail = [this](Error e) -> Result<FrameStats> {
    for (auto it = undo_.rbegin(); it != undo_.rend(); ++it) (*it)();
    undo_.clear();
    return e;
  };
  if (last_stage_ != Stage::None) {
    // Makes device writes (shader or transfer) visible to host reads of mapped memory.
    VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd_,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &b, 0, nullptr, 0, nullptr);
  }
  if (const VkResult r = vkEndCommandBuffer(cmd_); r != VK_SUCCESS)
    return fail(vk_error("vkEndCommandBuffer", r));
  const VkFence fence = fence_.get();
  if (const VkResult r = vkResetFences(device_, 1, &fence); r != VK_SUCCESS)
    return fail(vk_error("vkResetFences", r));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  if (const VkResult r = vkQueueSubmit(queue_, 1, &submit, fence); r != VK_SUCCESS)
    return fail(vk_error("vkQueueSubmit", r));
  const VkResult waited = vkWaitForFences(device_, 1, &fence, VK_TRUE, timeout_ns);
  if (waited != VK_SUCCESS) {
    // The frame may still be running: its command buffer cannot be reset, so none is begun again.
    lost_ = true;
    return fail(waited == VK_TIMEOUT ? make_error("GPU frame did not finish within the timeout")
                                     : vk_error("vkWaitForFences", waited));
  }
  undo_.clear();

  const std::uint32_t n = static_cast<std::uint32_t>(stats_.dispatches.size());
  if (queries_ && n > 0) {
    std::vector<std::uint64_t> ticks(2 * n);
    STEPMAP_VK_TRY(vkGetQueryPoolResults(
        device_, queries_.get(), 0, 2 * n, ticks.size() * sizeof(std::uint64_t), ticks.data(),
        sizeof(std::uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    auto ms_between = [&](std::uint64_t a, std::uint64_t b) {
      return static_cast<double>((b - a) & timestamp_mask_) * timestamp_period_ns_ * 1e-6;
    };
    for (std::uint32_t i = 0; i < n; ++i) {
      stats_.dispatches[i].gpu_ms = ms_between(ticks[2 * i], ticks[2 * i + 1]);
    }
    stats_.gpu_ms = ms_between(ticks[0], ticks[2 * n - 1]);
    stats_.has_gpu_times = true;
  }
  return stats_;
}

}  // namespace stepmap::vk
