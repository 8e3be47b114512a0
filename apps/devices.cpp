#include "stepmap/apps/devices.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/runtime/capabilities.h"
#include "stepmap/runtime/context.h"

namespace stepmap::apps {

namespace {

std::string memory_flags(std::uint32_t f) {
  std::string s;
  auto add = [&](std::uint32_t bit, const char* name) {
    if (!(f & bit)) return;
    if (!s.empty()) s += '|';
    s += name;
  };
  add(vk::kDeviceLocal, "device-local");
  add(vk::kHostVisible, "host-visible");
  add(vk::kHostCoherent, "host-coherent");
  add(vk::kHostCached, "host-cached");
  add(vk::kLazilyAllocated, "lazy");
  add(vk::kProtected, "protected");
  return s.empty() ? "none" : s;
}

}  // namespace

int run_devices(bool json) {
  auto instance = vk::Instance::create();
  if (!instance) {
    spdlog::error("{}", instance.message());
    return kExitEnvironment;
  }
  auto devices = vk::snapshot_devices(instance->get());
  if (!devices) {
    spdlog::error("{}", devices.message());
    return kExitEnvironment;
  }
  const char* selector = std::getenv("STEPMAP_DEVICE");
  auto chosen = vk::choose_device(*devices, selector ? selector : "");

  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& d : *devices) {
      nlohmann::json j;
      j["index"] = d.index;
      j["name"] = d.name;
      j["type"] = std::string(vk::to_string(d.type));
      j["api_version"] = vk::api_version_string(d.api_version);
      j["driver"] = d.driver_name;
      j["driver_info"] = d.driver_info;
      j["subgroup_size"] = d.subgroup_size;
      j["timestamp_valid_bits"] = d.timestamp_valid_bits;
      j["max_workgroup_invocations"] = d.max_workgroup_invocations;
      j["max_workgroup_count"] = {d.max_workgroup_count[0], d.max_workgroup_count[1],
                                  d.max_workgroup_count[2]};
      j["max_storage_buffer_range"] = d.max_storage_buffer_range;
      j["max_push_constants_bytes"] = d.max_push_constants_bytes;
      j["features"] = {{"storage_buffer_8bit", d.storage_buffer_8bit},
                       {"float32_atomic_min_max", d.float32_atomic_min_max},
                       {"float32_atomic_add", d.float32_atomic_add}};
      for (const auto& h : d.memory_heaps)
        j["memory_heaps"].push_back({{"bytes", h.size_bytes}, {"device_local", h.device_local}});
      for (const auto& t : d.memory_types)
        j["memory_types"].push_back({{"heap", t.heap}, {"flags", memory_flags(t.flags)}});
      const auto why = vk::rejection_reason(d);
      j["usable"] = !why.has_value();
      if (why) j["rejected_because"] = *why;
      j["chosen"] = chosen.ok() && *chosen == d.index;
      out.push_back(j);
    }
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    if (devices->empty()) std::printf("no Vulkan devices\n");
    for (const auto& d : *devices) {
      const bool is_chosen = chosen.ok() && *chosen == d.index;
      std::printf("%s[%u] %s\n", is_chosen ? "* " : "  ", d.index, d.name.c_str());
      std::printf("      type %s, Vulkan %s, driver %s %s\n",
                  std::string(vk::to_string(d.type)).c_str(),
                  vk::api_version_string(d.api_version).c_str(), d.driver_name.c_str(),
                  d.driver_info.c_str());
      std::printf(
          "      subgroup %u, workgroup <= %u invocations, groups <= %u x %u x %u, "
          "storage range %llu MiB, push constants %u B, timestamps %u bits\n",
          d.subgroup_size, d.max_workgroup_invocations, d.max_workgroup_count[0],
          d.max_workgroup_count[1], d.max_workgroup_count[2],
          static_cast<unsigned long long>(d.max_storage_buffer_range >> 20),
          d.max_push_constants_bytes, d.timestamp_valid_bits);
      std::printf(
          "      features: 8-bit storage %s, float32 atomic min/max %s, float32 atomic add %s\n",
          d.storage_buffer_8bit ? "yes" : "no", d.float32_atomic_min_max ? "yes" : "no",
          d.float32_atomic_add ? "yes" : "no");
      for (std::size_t h = 0; h < d.memory_heaps.size(); ++h) {
        std::printf("      heap %zu: %llu MiB%s\n", h,
                    static_cast<unsigned long long>(d.memory_heaps[h].size_bytes >> 20),
                    d.memory_heaps[h].device_local ? " device-local" : "");
      }
      for (std::size_t t = 0; t < d.memory_types.size(); ++t) {
        std::printf("      memory type %zu (heap %u): %s\n", t, d.memory_types[t].heap,
                    memory_flags(d.memory_types[t].flags).c_str());
      }
      if (auto why = vk::rejection_reason(d)) std::printf("      not usable: %s\n", why->c_str());
    }
  }
  if (!chosen) {
    spdlog::error("{}", chosen.message());
    return kExitEnvironment;
  }
  return kExitOk;
}

}  // namespace stepmap::apps
