#include "stepmap/runtime/capabilities.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <sstream>

namespace stepmap::vk {

std::string_view to_string(DeviceType type) {
  switch (type) {
    case DeviceType::DiscreteGpu:
      return "discrete GPU";
    case DeviceType::IntegratedGpu:
      return "integrated GPU";
    case DeviceType::VirtualGpu:
      return "virtual GPU";
    case DeviceType::Cpu:
      return "CPU";
    case DeviceType::Other:
      break;
  }
  return "other";
}

std::string api_version_string(std::uint32_t v) {
  return std::to_string(v >> 22 & 0x7Fu) + "." + std::to_string(v >> 12 & 0x3FFu) + "." +
         std::to_string(v & 0xFFFu);
}

std::optional<std::string> rejection_reason(const DeviceSnapshot& d,
                                            const DeviceRequirements& needs) {
  if (!d.compute_queue_family) return "it has no compute queue";
  if (d.api_version < needs.min_api_version) {
    return "it supports Vulkan " + api_version_string(d.api_version) + ", stepmap needs " +
           api_version_string(needs.min_api_version);
  }
  if (d.max_push_constants_bytes < needs.min_push_constants_bytes) {
    return "it offers " + std::to_string(d.max_push_constants_bytes) +
           " bytes of push constants, the kernels need " +
           std::to_string(needs.min_push_constants_bytes);
  }
  if (d.max_storage_buffer_range < needs.min_storage_buffer_range) {
    return "its storage-buffer range is " + std::to_string(d.max_storage_buffer_range) + " bytes";
  }
  if (d.memory_types.empty()) return "it reports no memory types";
  return std::nullopt;
}

namespace {

int type_rank(DeviceType t) {
  switch (t) {
    case DeviceType::DiscreteGpu:
      return 4;
    case DeviceType::IntegratedGpu:
      return 3;
    case DeviceType::VirtualGpu:
      return 2;
    case DeviceType::Cpu:
      return 1;
    case DeviceType::Other:
      break;
  }
  return 0;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string describe(const DeviceSnapshot& d) {
  return "device " + std::to_string(d.index) + " '" + d.name + "' (" +
         std::string(to_string(d.type)) + ")";
}

}  // namespace

Result<std::uint32_t> choose_device(std::span<const DeviceSnapshot> devices,
                                    std::string_view selector, const DeviceRequirements& needs) {
  if (devices.empty()) {
    return make_error(
        "no Vulkan device found. Install a Vulkan driver: on Debian/Ubuntu `apt-get install "
        "mesa-vulkan-drivers` gives the CPU driver (lavapipe) and Mesa's GPU drivers; NVIDIA and "
        "AMD cards need their vendor's driver. If one is installed, check VK_DRIVER_FILES / "
        "VK_ICD_FILENAMES.");
  }
  if (!selector.empty()) {
    std::optional<std::uint32_t> picked;
    std::uint32_t as_index = 0;
    const auto [end, ec] =
        std::from_chars(selector.data(), selector.data() + selector.size(), as_index);
    if (ec == std::errc{} && end == selector.data() + selector.size()) {
      for (const auto& d : devices) {
        if (d.index == as_index) picked = d.index;
      }
    } else {
      const std::string needle = lower(selector);
      for (const auto& d : devices) {
        if (lower(d.name).find(needle) != std::string::npos) {
          picked = d.index;
          break;
        }
      }
    }
    if (!picked) {
      std::string msg = "no Vulkan device matches '" + std::string(selector) + "'; devices are:";
      for (const auto& d : devices) msg += "\n  " + describe(d);
      return make_error(msg);
    }
    for (const auto& d : devices) {
      if (d.index != *picked) continue;
      if (auto why = rejection_reason(d, needs)) {
        return make_error("selected " + describe(d) + " cannot run stepmap: " + *why);
      }
    }
    return *picked;
  }

  const DeviceSnapshot* best = nullptr;
  std::string rejected;
  for (const auto& d : devices) {
    if (auto why = rejection_reason(d, needs)) {
      rejected += "\n  " + describe(d) + ": " + *why;
      continue;
    }
    if (!best || type_rank(d.type) > type_rank(best->type)) best = &d;
  }
  if (!best) return make_error("no usable Vulkan device:" + rejected);
  return best->index;
}

Result<MemoryChoice> choose_memory_type(std::span<const MemoryType> types,
                                        std::uint32_t allowed_types, MemoryUse use) {
  constexpr std::uint32_t kMappable = kHostVisible | kHostCoherent;
  auto allowed = [&](std::uint32_t i) {
    return (allowed_types >> i & 1u) != 0;
  };
  auto has = [&](std::uint32_t i, std::uint32_t bits) {
    return (types[i].flags & bits) == bits;
  };

  // Scores each allowed type; the highest wins, the lower index on ties (drivers list their
  // preferred types first). A negative score excludes the type.
  auto score = [&](std::uint32_t i) -> int {
    if (types[i].flags & (kProtected | kLazilyAllocated)) return -1;
    switch (use) {
      case MemoryUse::Device:
        return (has(i, kDeviceLocal) ? 4 : 0) + (has(i, kMappable) ? 2 : 0);
      case MemoryUse::Upload:
        if (!has(i, kMappable)) return -1;
        return has(i, kDeviceLocal) ? 0 : 1;
      case MemoryUse::Readback:
        if (!has(i, kMappable)) return -1;
        return has(i, kHostCached) ? 1 : 0;
    }
    return -1;
  };

  int best_score = -1;
  std::uint32_t best = 0;
  for (std::uint32_t i = 0; i < types.size() && i < 32; ++i) {
    if (!allowed(i)) continue;
    const int s = score(i);
    if (s > best_score) {
      best_score = s;
      best = i;
    }
  }
  if (best_score < 0) {
    std::ostringstream msg;
    msg << "no memory type fits a "
        << (use == MemoryUse::Device   ? "device"
            : use == MemoryUse::Upload ? "upload"
                                       : "readback")
        << " buffer (allowed type bits 0x" << std::hex << allowed_types << ")";
    return make_error(msg.str());
  }
  return MemoryChoice{best, has(best, kMappable)};
}

}  // namespace stepmap::vk

namespace stepmap::vk {

std::vector<std::string> optional_device_extensions(const DeviceSnapshot& device) {
  std::vector<std::string> out;
  // The snapshot reports min/max only when both extensions are present (context.cpp).
  if (device.float32_atomic_min_max) {
    out.emplace_back("VK_EXT_shader_atomic_float");
    out.emplace_back("VK_EXT_shader_atomic_float2");
  }
  return out;
}

}  // namespace stepmap::vk
