#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

#include "stepmap/kernels/warp_ground.h"
#include "stepmap/runtime/buffer.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/pipeline.h"
#include "stepmap/shaders/layouts/warp_ground.h"
#include "vulkan_fixture.h"

namespace stepmap {
namespace {

class Runtime : public test::VulkanTest {};

// The gate itself: the layer is on, and an invalid call is counted (and so would fail a test).
TEST_F(Runtime, ValidationLayerCountsAnInvalidCall) {
  ASSERT_TRUE(ctx().validation_enabled());
  const std::uint32_t before = ctx().validation_errors();
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO,
                          nullptr,
                          0,
                          256,
                          0,
                          VK_SHARING_MODE_EXCLUSIVE,
                          0,
                          nullptr};  // usage 0 is invalid
  VkBuffer buffer = VK_NULL_HANDLE;
  const VkResult r = vkCreateBuffer(ctx().device(), &info, nullptr, &buffer);
  if (r == VK_SUCCESS) vkDestroyBuffer(ctx().device(), buffer, nullptr);
  EXPECT_GT(ctx().validation_errors(), before);
  bool named = false;
  for (const auto& m : ctx().validation_messages()) named |= m.find("usage") != std::string::npos;
  EXPECT_TRUE(named) << "the message should name the bad field";
  accept_validation_errors();
}

TEST_F(Runtime, DeviceSnapshotIsFilled) {
  const vk::DeviceSnapshot& s = ctx().snapshot();
  EXPECT_FALSE(s.name.empty());
  EXPECT_GT(s.subgroup_size, 0u);
  EXPECT_GE(s.max_push_constants_bytes, 128u);
  EXPECT_FALSE(s.memory_types.empty());
  EXPECT_TRUE(s.compute_queue_family.has_value());
  std::printf("device under test: %s, subgroup %u\n", ctx().device_label().c_str(),
              s.subgroup_size);
}

TEST_F(Runtime, RefusesGroupCountsBeyondTheLimitAndWrongPushSizes) {
  auto pipeline = vk::ComputePipeline::create(
      ctx(), kernels::warp_ground_pipeline_desc({8, 8, std::nullopt}, false));
  ASSERT_TRUE(pipeline.ok()) << pipeline.message();
  auto rec = vk::FrameRecorder::create(ctx());
  ASSERT_TRUE(rec.ok());
  const layouts::WarpGroundPush push{};
  const auto push_bytes = std::as_bytes(std::span(&push, 1));

  // Outside begin(): refused.
  EXPECT_FALSE(rec->dispatch(*pipeline, VK_NULL_HANDLE, push_bytes, 1).ok());
  ASSERT_TRUE(rec->begin().ok());
  EXPECT_FALSE(rec->begin().ok()) << "a second begin() while recording";
  // One group past the device limit in each dimension, and zero groups: refused before recording
  // (lavapipe would silently run an oversized dispatch).
  const auto& limit = ctx().snapshot().max_workgroup_count;
  auto over_x = rec->dispatch(*pipeline, VK_NULL_HANDLE, push_bytes, limit[0] + 1, 1, 1);
  ASSERT_FALSE(over_x.ok());
  EXPECT_NE(over_x.message().find("device limit"), std::string::npos) << over_x.message();
  EXPECT_FALSE(rec->dispatch(*pipeline, VK_NULL_HANDLE, push_bytes, 1, limit[1] + 1, 1).ok());
  EXPECT_FALSE(rec->dispatch(*pipeline, VK_NULL_HANDLE, push_bytes, 1, 1, limit[2] + 1).ok());
  EXPECT_FALSE(rec->dispatch(*pipeline, VK_NULL_HANDLE, push_bytes, 0, 1, 1).ok());
  // Push constants of the wrong size: refused.
  auto short_push = rec->dispatch(*pipeline, VK_NULL_HANDLE, push_bytes.first(64), 1);
  ASSERT_FALSE(short_push.ok());
  EXPECT_NE(short_push.message().find("push constants"), std::string::npos);
  // An upload larger than its buffer: refused.
  auto buf = vk::StorageBuffer::create(ctx(), 64, vk::HostAccess::Write);
  ASSERT_TRUE(buf.ok());
  std::array<std::byte, 65> too_big{};
  EXPECT_FALSE(rec->upload(*buf, too_big).ok());
  auto stats = rec->submit_and_wait();
  ASSERT_TRUE(stats.ok());
  EXPECT_TRUE(stats->dispatches.empty()) << "nothing refused may have been recorded";
  EXPECT_EQ(stats->bytes_host_to_device, 0u);
}

TEST_F(Runtime, BufferOfZeroBytesIsAnError) {
  auto b = vk::StorageBuffer::create(ctx(), 0, vk::HostAccess::None);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.message().find("size"), std::string::npos);
}

// A discarded frame runs none of its work, on mapped and on staged memory alike, and its undo
// actions run in place of it; a frame after it records and submits as usual.
TEST_F(Runtime, DiscardedFrameRunsNothing) {
  for (vk::Context* c : {&ctx(), &staged_ctx()}) {
    auto buffer = vk::StorageBuffer::create(*c, 64, vk::HostAccess::ReadWrite);
    auto rec = vk::FrameRecorder::create(*c);
    ASSERT_TRUE(buffer && rec);
    ASSERT_TRUE(rec->begin());
    ASSERT_TRUE(rec->fill(*buffer, 7u));
    ASSERT_TRUE(rec->download(*buffer));
    ASSERT_TRUE(rec->submit_and_wait());
    ASSERT_EQ(buffer->read_words(16), std::vector<std::uint32_t>(16, 7u));

    ASSERT_TRUE(rec->begin());
    ASSERT_TRUE(rec->fill(*buffer, 9u));
    int undone = 0;
    rec->on_discard([&] { ++undone; });
    rec->discard();
    EXPECT_FALSE(rec->recording());
    EXPECT_EQ(undone, 1);
    EXPECT_FALSE(rec->submit_and_wait()) << "a discarded frame cannot be submitted";
    rec->discard();  // nothing being recorded: no effect
    EXPECT_EQ(undone, 1);

    ASSERT_TRUE(rec->begin());
    rec->on_discard([&] { ++undone; });
    ASSERT_TRUE(rec->download(*buffer));
    ASSERT_TRUE(rec->submit_and_wait());
    EXPECT_EQ(buffer->read_words(16), std::vector<std::uint32_t>(16, 7u)) << "the fill ran";
    EXPECT_EQ(undone, 1) << "a submitted frame's undo ran";
  }
}

// No Vulkan driver at all: the program says which package to install and exits non-zero.
TEST(NoDevice, StepmapNamesThePackageAndExitsNonZero) {
  const std::string cmd = std::string(
                              "env -u VK_ADD_DRIVER_FILES VK_DRIVER_FILES=/nonexistent/none.json "
                              "VK_ICD_FILENAMES=/nonexistent/none.json ") +
                          STEPMAP_BINARY + " devices 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) output += buf;
  const int status = pclose(pipe);
  EXPECT_NE(status, 0) << output;
  EXPECT_NE(output.find("mesa-vulkan-drivers"), std::string::npos) << output;
}

}  // namespace
}  // namespace stepmap
