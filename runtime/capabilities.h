#pragma once
// What a Vulkan device can do, captured once as plain data, and the decisions made from it.
// Everything here is a pure function over the snapshot, so device choice and memory choice are
// unit-tested with hand-built snapshots on machines without any GPU. No Vulkan calls in here.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap::vk {

enum class DeviceType { Other, IntegratedGpu, DiscreteGpu, VirtualGpu, Cpu };
std::string_view to_string(DeviceType type);

// Bit values follow VkMemoryPropertyFlagBits so a snapshot can be filled straight from Vulkan.
enum MemoryFlag : std::uint32_t {
  kDeviceLocal = 0x1,
  kHostVisible = 0x2,
  kHostCoherent = 0x4,
  kHostCached = 0x8,
  kLazilyAllocated = 0x10,
  kProtected = 0x20,
};

struct MemoryType {
  std::uint32_t flags = 0;  // MemoryFlag bits
  std::uint32_t heap = 0;
};

struct MemoryHeap {
  std::uint64_t size_bytes = 0;
  bool device_local = false;
};

struct DeviceSnapshot {
  std::uint32_t index = 0;  // position in vkEnumeratePhysicalDevices
  std::string name;
  DeviceType type = DeviceType::Other;
  std::uint32_t api_version = 0;  // VK_MAKE_API_VERSION encoding
  std::uint32_t driver_version = 0;
  std::uint32_t vendor_id = 0;
  std::string driver_name;  // VkPhysicalDeviceDriverProperties, empty before Vulkan 1.2
  std::string driver_info;

  std::optional<std::uint32_t> compute_queue_family;  // a family with VK_QUEUE_COMPUTE_BIT
  std::uint32_t timestamp_valid_bits = 0;             // of that family; 0 = no timestamps
  float timestamp_period_ns = 0.0f;

  std::uint32_t subgroup_size = 0;
  std::uint32_t max_workgroup_invocations = 0;
  std::uint32_t max_workgroup_size[3] = {0, 0, 0};
  std::uint32_t max_workgroup_count[3] = {0, 0, 0};
  std::uint32_t max_push_constants_bytes = 0;
  std::uint64_t max_storage_buffer_range = 0;
  std::uint32_t max_texel_buffer_elements = 0;  // Vulkan guarantees 65536

  // Features the kernels can use when present.
  bool storage_buffer_8bit = false;  // VK_KHR_8bit_storage / Vulkan 1.2
  bool float32_atomic_min_max =
      false;                        // VK_EXT_shader_atomic_float2 shaderBufferFloat32AtomicMinMax
  bool float32_atomic_add = false;  // VK_EXT_shader_atomic_float shaderBufferFloat32AtomicAdd

  std::vector<MemoryType> memory_types;
  std::vector<MemoryHeap> memory_heaps;
};

// What every stepmap kernel needs of a device; a device short of any of it is rejected with the
// reason. Vulkan 1.1 for subgroup queries, 128-byte push constants (the Vulkan minimum, which the
// kernels' layouts are sized to), and 1 MiB of storage-buffer range.
struct DeviceRequirements {
  std::uint32_t min_api_version = (1u << 22) | (1u << 12);  // 1.1.0
  std::uint32_t min_push_constants_bytes = 128;
  std::uint64_t min_storage_buffer_range = 1u << 20;
};

// Why a device cannot run stepmap, or nullopt when it can.
std::optional<std::string> rejection_reason(const DeviceSnapshot& device,
                                            const DeviceRequirements& needs = {});

// Picks the device: `selector` (from --device or STEPMAP_DEVICE) is an index or a case-insensitive
// substring of the name; empty means the best usable device by type, discrete > integrated >
// virtual > CPU > other, the lower index on ties. The error names every device and why it was
// passed over, or says which package gives a driver when there are none.
Result<std::uint32_t> choose_device(std::span<const DeviceSnapshot> devices,
                                    std::string_view selector,
                                    const DeviceRequirements& needs = {});

// Where a buffer lives.
enum class MemoryUse {
  Device,    // bound by kernels; mapped directly when the chosen type is host-visible
  Upload,    // staging source the host writes
  Readback,  // staging destination the host reads
};

struct MemoryChoice {
  std::uint32_t type_index = 0;
  bool host_mappable = false;  // host-visible and host-coherent: memcpy works without flushes
};

// Chooses a memory type from `allowed_types` (VkMemoryRequirements::memoryTypeBits).
//  Device:   device-local first; among those, host-mappable ones (UMA, resizable BAR, lavapipe),
//            so no staging copy is needed; otherwise any allowed type.
//  Upload:   host-mappable, preferring not device-local (keep scarce BAR/VRAM for kernels).
//  Readback: host-mappable, preferring host-cached (reads from uncached memory are slow).
Result<MemoryChoice> choose_memory_type(std::span<const MemoryType> types,
                                        std::uint32_t allowed_types, MemoryUse use);

// Whether a device buffer must be reached through staging copies: when its memory cannot be mapped,
// or when the caller forces it (tests use that to run the staging path on lavapipe, whose only
// memory type is both device-local and host-visible).
inline bool needs_staging(const MemoryChoice& device_memory, bool force_staging) {
  return force_staging || !device_memory.host_mappable;
}

// The device extensions a context enables on `device` for the features above, in dependency
// order (VK_EXT_shader_atomic_float2 requires VK_EXT_shader_atomic_float).
std::vector<std::string> optional_device_extensions(const DeviceSnapshot& device);

std::string api_version_string(std::uint32_t version);

}  // namespace stepmap::vk
