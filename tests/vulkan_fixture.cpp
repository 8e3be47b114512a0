#include "vulkan_fixture.h"

#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>

namespace stepmap::test {

namespace {

struct Shared {
  std::optional<vk::Context> plain;
  std::optional<vk::Context> staged;
  std::string error;
  bool tried = false;
};

Shared& shared() {
  static Shared s;
  if (!s.tried) {
    s.tried = true;
    vk::ContextOptions options;
    options.validation = vk::Validation::Required;
    auto plain = vk::Context::create(options);
    if (!plain) {
      s.error = plain.message();
      return s;
    }
    s.plain.emplace(std::move(plain.value()));
  }
  return s;
}

// Destroys the shared contexts after the last test, while the loader and the validation layer
// are still intact: left to static destruction at exit, the layer's own globals may already be
// gone when vkDestroyDevice reaches it (seen with two instances on lavapipe).
class ReleaseContexts : public ::testing::Environment {
 public:
  void TearDown() override {
    shared().staged.reset();
    shared().plain.reset();
  }
};

[[maybe_unused]] ::testing::Environment* const kReleaseContexts =
    ::testing::AddGlobalTestEnvironment(new ReleaseContexts);

}  // namespace

bool vulkan_required() {
  const char* v = std::getenv("STEPMAP_REQUIRE_VULKAN");
  return v && std::strcmp(v, "0") != 0 && *v != '\0';
}

void VulkanTest::SetUp() {
  Shared& s = shared();
  if (!s.plain) {
    if (vulkan_required()) {
      FAIL() << "STEPMAP_REQUIRE_VULKAN is set but no Vulkan context: " << s.error;
    }
    GTEST_SKIP() << "SKIPPED (no Vulkan device with validation): " << s.error;
  }
  ctx_ = &*s.plain;
  errors_at_start_ = ctx_->validation_errors();
  if (s.staged) staged_errors_at_start_ = s.staged->validation_errors();
}

vk::Context& VulkanTest::staged_ctx() {
  Shared& s = shared();
  if (!s.staged) {
    vk::ContextOptions options;
    options.validation = vk::Validation::Required;
    options.force_staging = true;
    auto staged = vk::Context::create(options);
    EXPECT_TRUE(staged.ok()) << (staged.ok() ? "" : staged.message());
    if (!staged.ok()) return *ctx_;
    s.staged.emplace(std::move(staged.value()));
    staged_errors_at_start_ = 0;
  }
  return *s.staged;
}

void VulkanTest::accept_validation_errors() {
  errors_at_start_ = ctx_->validation_errors();
  Shared& s = shared();
  if (s.staged) staged_errors_at_start_ = s.staged->validation_errors();
}

void VulkanTest::TearDown() {
  if (!ctx_) return;
  auto check = [](const vk::Context& c, std::uint32_t before, const char* which) {
    const std::uint32_t now = c.validation_errors();
    if (now != before) {
      std::string all;
      for (const auto& m : c.validation_messages()) all += "\n  " + m;
      ADD_FAILURE() << (now - before) << " Vulkan validation error(s) on the " << which
                    << " context during this test:" << all;
    }
  };
  check(*ctx_, errors_at_start_, "default");
  Shared& s = shared();
  if (s.staged) check(*s.staged, staged_errors_at_start_, "forced-staging");
}

}  // namespace stepmap::test
