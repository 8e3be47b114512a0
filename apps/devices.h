#pragma once
namespace stepmap::apps {
// `stepmap devices`: every Vulkan device with what the kernels care about; `json` for machines.
int run_devices(bool json);
}  // namespace stepmap::apps
