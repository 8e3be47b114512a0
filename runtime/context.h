#pragma once
// The Vulkan instance, the validation messenger, the chosen device and its compute queue.
// Thin code: every decision is made by the pure functions in capabilities.h.
#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/runtime/capabilities.h"

namespace stepmap::vk {

enum class Validation {
  Off,          // production: no layer
  IfAvailable,  // use the Khronos layer when installed
  Required,     // tests: fail creation when the layer is missing
};

struct ContextOptions {
  Validation validation = Validation::Off;
  std::string device_selector;  // index or name substring; empty = STEPMAP_DEVICE, then automatic
  bool force_staging = false;   // reach every device buffer through transfer copies
  // SPIR-V that replaces the built-in words of the pipelines of these names (PipelineDesc::name,
  // which is the shader's name): a modified or deliberately broken shader for `stepmap
  // conformance`. Empty in production.
  std::map<std::string, std::vector<std::uint32_t>> spirv_overrides;
};

// Counts what the validation layer reports. Shared by address with the debug messenger, so it
// lives on the heap and outlives the messenger.
struct ValidationLog {
  std::atomic<std::uint32_t> errors{0};
  std::atomic<std::uint32_t> warnings{0};
  std::mutex mutex;
  std::vector<std::string> messages;  // the first few errors and warnings, for test output
};

// Reads every physical device into snapshots (used by Context and by `stepmap devices`).
Result<std::vector<DeviceSnapshot>> snapshot_devices(VkInstance instance);

class Context {
 public:
  static Result<Context> create(const ContextOptions& options);

  Context(Context&& other) noexcept;
  Context& operator=(Context&& other) noexcept;
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context();

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return queue_family_; }
  const DeviceSnapshot& snapshot() const { return snapshot_; }
  const std::vector<DeviceSnapshot>& all_devices() const { return all_devices_; }
  bool force_staging() const { return force_staging_; }
  // The SPIR-V that replaces pipeline `name`'s built-in words, or null.
  const std::vector<std::uint32_t>* spirv_override(const std::string& name) const;

  bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }
  std::uint32_t validation_errors() const { return log_->errors.load(); }
  std::uint32_t validation_warnings() const { return log_->warnings.load(); }
  std::vector<std::string> validation_messages() const;

  // A label for benchmarks and logs: "<device name> (<driver>)".
  std::string device_label() const;

 private:
  Context() = default;
  void destroy();

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  DeviceSnapshot snapshot_{};
  std::vector<DeviceSnapshot> all_devices_;
  bool force_staging_ = false;
  std::map<std::string, std::vector<std::uint32_t>> spirv_overrides_;
  std::unique_ptr<ValidationLog> log_ = std::make_unique<ValidationLog>();
};

// Creates a bare instance (no device) for listing devices.
class Instance {
 public:
  static Result<Instance> create();
  Instance(Instance&& o) noexcept : instance_(o.instance_) { o.instance_ = VK_NULL_HANDLE; }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  Instance& operator=(Instance&&) = delete;
  ~Instance();
  VkInstance get() const { return instance_; }

 private:
  explicit Instance(VkInstance i) : instance_(i) {}
  VkInstance instance_ = VK_NULL_HANDLE;
};

}  // namespace stepmap::vk
