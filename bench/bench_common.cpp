#include "stepmap/bench/bench_common.h"

#include <optional>

namespace stepmap::bench {

namespace {
std::optional<vk::Context> g_context;
std::string g_error;
bool g_tried = false;
}  // namespace

vk::Context* vulkan_context(std::string* why) {
  if (!g_tried) {
    g_tried = true;
    auto ctx = vk::Context::create(vk::ContextOptions{});
    if (ctx) {
      g_context.emplace(std::move(ctx.value()));
    } else {
      g_error = ctx.message();
    }
  }
  if (!g_context && why) *why = g_error;
  return g_context ? &*g_context : nullptr;
}

void release_vulkan() {
  g_context.reset();
}

}  // namespace stepmap::bench
