#pragma once
#include <string>

#include "stepmap/runtime/context.h"

namespace stepmap::bench {

// The process's Vulkan context (no validation: it is timed), or null with the reason.
vk::Context* vulkan_context(std::string* why);
void release_vulkan();

void register_warp_benchmarks();
void register_planner_benchmarks();
void register_sim_benchmarks();
void register_depth_benchmarks();
void register_camera_benchmarks();
void register_demo_benchmarks();

}  // namespace stepmap::bench
