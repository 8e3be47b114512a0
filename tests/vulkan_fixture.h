#pragma once
// Tests that need a Vulkan device derive from VulkanTest. The context runs with the Khronos
// validation layer and an explicit debug messenger; any validation error during a test fails it.
// Without a device (or without the layer) the test is skipped visibly on a developer machine and
// fails when STEPMAP_REQUIRE_VULKAN=1 (set by .ci/run).
#include <gtest/gtest.h>

#include <memory>

#include "stepmap/runtime/context.h"

namespace stepmap::test {

bool vulkan_required();

class VulkanTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  // The shared context of this process: staging forced or not.
  vk::Context& ctx() { return *ctx_; }
  vk::Context& staged_ctx();

  // For tests that provoke validation errors on purpose: they are not held against the test.
  void accept_validation_errors();

 private:
  vk::Context* ctx_ = nullptr;
  std::uint32_t errors_at_start_ = 0;
  std::uint32_t staged_errors_at_start_ = 0;
};

}  // namespace stepmap::test
