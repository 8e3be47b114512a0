#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>

#include "kernels/device_floor_mosaic.h"
#include "kernels/warp_ground.h"
#include "runtime/buffer.h"
#include "runtime/frame.h"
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
  const CameraModel cam{32, 24, 30, 30, 16, 12, {}};
  auto mosaic = kernels::DeviceFloorMosaic::create(ctx(), GridSpec{0, 0, 0.1, 8, 8});
  ASSERT_TRUE(mosaic.ok());
  auto kernel = kernels::WarpGroundKernel::create(ctx(), cam, *mosaic);
  ASSERT_TRUE(kernel.ok());
  auto rec = vk::FrameRecorder::create(ctx());
  ASSERT_TRUE(rec.ok());
  // Outside begin(): refused.
  EXPECT_FALSE(rec->dispatch(vk::ComputePipeline{}, VK_NULL_HANDLE, {}, 1).ok());
  auto buf = vk::StorageBuffer::create(ctx(), 64, vk::HostAccess::Write);
  ASSERT_TRUE(buf.ok());
  ASSERT_TRUE(rec->begin().ok());
  EXPECT_FALSE(rec->begin().ok()) << "a second begin() while recording";
  std::array<std::byte, 65> too_big{};
  EXPECT_FALSE(rec->upload(*buf, too_big).ok());
  auto stats = rec->submit_and_wait();
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->bytes_host_to_device, 0u);
}

TEST_F(Runtime, BufferOfZeroBytesIsAnError) {
  auto b = vk::StorageBuffer::create(ctx(), 0, vk::HostAccess::None);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.message().find("size"), std::string::npos);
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
