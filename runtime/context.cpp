#include "stepmap/runtime/context.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "stepmap/runtime/live_objects.h"
#include "stepmap/runtime/vk_check.h"

namespace stepmap::vk {

const char* result_name(VkResult r) {
  switch (r) {
    case VK_SUCCESS:
      return "VK_SUCCESS";
    case VK_NOT_READY:
      return "VK_NOT_READY";
    case VK_TIMEOUT:
      return "VK_TIMEOUT";
    case VK_INCOMPLETE:
      return "VK_INCOMPLETE";
    case VK_ERROR_OUT_OF_HOST_MEMORY:
      return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
      return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED:
      return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST:
      return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_MEMORY_MAP_FAILED:
      return "VK_ERROR_MEMORY_MAP_FAILED";
    case VK_ERROR_LAYER_NOT_PRESENT:
      return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT:
      return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT:
      return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER:
      return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_TOO_MANY_OBJECTS:
      return "VK_ERROR_TOO_MANY_OBJECTS";
    case VK_ERROR_FORMAT_NOT_SUPPORTED:
      return "VK_ERROR_FORMAT_NOT_SUPPORTED";
    case VK_ERROR_FRAGMENTED_POOL:
      return "VK_ERROR_FRAGMENTED_POOL";
    case VK_ERROR_OUT_OF_POOL_MEMORY:
      return "VK_ERROR_OUT_OF_POOL_MEMORY";
    default:
      return "VkResult (unnamed code)";
  }
}

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

const char* const kNoDriverHelp =
    "no Vulkan driver could be loaded. Install one: on Debian/Ubuntu `apt-get install "
    "mesa-vulkan-drivers` gives the CPU driver (lavapipe); GPUs need their vendor's driver. If one "
    "is installed, check VK_DRIVER_FILES / VK_ICD_FILENAMES.";

bool has_layer(const char* name) {
  std::uint32_t count = 0;
  if (vkEnumerateInstanceLayerProperties(&count, nullptr) != VK_SUCCESS) return false;
  std::vector<VkLayerProperties> layers(count);
  if (vkEnumerateInstanceLayerProperties(&count, layers.data()) != VK_SUCCESS) return false;
  return std::any_of(layers.begin(), layers.end(), [&](const VkLayerProperties& l) {
    return std::strcmp(l.layerName, name) == 0;
  });
}

bool has_instance_extension(const char* layer, const char* name) {
  std::uint32_t count = 0;
  if (vkEnumerateInstanceExtensionProperties(layer, &count, nullptr) != VK_SUCCESS) return false;
  std::vector<VkExtensionProperties> exts(count);
  if (vkEnumerateInstanceExtensionProperties(layer, &count, exts.data()) != VK_SUCCESS)
    return false;
  return std::any_of(exts.begin(), exts.end(), [&](const VkExtensionProperties& e) {
    return std::strcmp(e.extensionName, name) == 0;
  });
}

std::vector<std::string> device_extensions(VkPhysicalDevice pd) {
  std::uint32_t count = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> exts(count);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &count, exts.data());
  std::vector<std::string> names;
  names.reserve(count);
  for (const auto& e : exts) names.emplace_back(e.extensionName);
  return names;
}

bool contains(const std::vector<std::string>& names, const char* name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT /*types*/,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* log = static_cast<ValidationLog*>(user);
  const bool error = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) != 0;
  const bool warning = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) != 0;
  if (!error && !warning) return VK_FALSE;
  (error ? log->errors : log->warnings).fetch_add(1);
  const char* text = data && data->pMessage ? data->pMessage : "(no message)";
  {
    std::lock_guard<std::mutex> lock(log->mutex);
    if (log->messages.size() < 32) {
      log->messages.push_back(std::string(error ? "validation error: " : "validation warning: ") +
                              text);
    }
  }
  std::fprintf(stderr, "[vulkan %s] %s\n", error ? "validation error" : "validation warning", text);
  return VK_FALSE;  // never abort the call: the count is what fails a test
}

struct InstanceParts {
  VkInstance instance = VK_NULL_HANDLE;
  bool debug_utils = false;
};

Result<InstanceParts> create_instance(bool with_layer) {
  std::uint32_t loader_version = VK_API_VERSION_1_0;
  if (vkEnumerateInstanceVersion(&loader_version) != VK_SUCCESS)
    loader_version = VK_API_VERSION_1_0;
  if (loader_version < VK_API_VERSION_1_1) {
    return make_error("the Vulkan loader supports only " + api_version_string(loader_version) +
                      "; stepmap needs 1.1 or later (install a newer libvulkan1)");
  }

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  bool debug_utils = false;
  if (with_layer) {
    layers.push_back(kValidationLayer);
    debug_utils = has_instance_extension(nullptr, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) ||
                  has_instance_extension(kValidationLayer, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (debug_utils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkInstanceCreateFlags flags = 0;
  if (has_instance_extension(nullptr, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
    // Lets the loader list portability drivers (MoltenVK) as well.
    extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "stepmap";
  app.applicationVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  app.pEngineName = "stepmap";
  app.apiVersion = std::min<std::uint32_t>(loader_version, VK_API_VERSION_1_3);

  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.flags = flags;
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();

  VkInstance instance = VK_NULL_HANDLE;
  const VkResult r = vkCreateInstance(&info, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) return make_error(kNoDriverHelp);
  if (r != VK_SUCCESS) return vk_error("vkCreateInstance", r);
  detail::count_instance(+1);
  return InstanceParts{instance, debug_utils};
}

DeviceType device_type(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return DeviceType::DiscreteGpu;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return DeviceType::IntegratedGpu;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return DeviceType::VirtualGpu;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return DeviceType::Cpu;
    default:
      return DeviceType::Other;
  }
}

DeviceSnapshot snapshot_of(VkPhysicalDevice pd, std::uint32_t index) {
  DeviceSnapshot s;
  s.index = index;
  const std::vector<std::string> exts = device_extensions(pd);

  VkPhysicalDeviceProperties base{};
  vkGetPhysicalDeviceProperties(pd, &base);
  const bool v12 = base.apiVersion >= VK_API_VERSION_1_2;

  // Only structures whose version or extension the device has may be chained: chaining others is
  // itself invalid usage, which the validation layer reports.
  VkPhysicalDeviceSubgroupProperties subgroup{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &subgroup;
  if (v12 || contains(exts, VK_KHR_DRIVER_PROPERTIES_EXTENSION_NAME)) subgroup.pNext = &driver;
  vkGetPhysicalDeviceProperties2(pd, &props);

  s.name = base.deviceName;
  s.type = device_type(base.deviceType);
  s.api_version = base.apiVersion;
  s.driver_version = base.driverVersion;
  s.vendor_id = base.vendorID;
  if (subgroup.pNext) {
    s.driver_name = driver.driverName;
    s.driver_info = driver.driverInfo;
  }
  s.subgroup_size = subgroup.subgroupSize;
  const VkPhysicalDeviceLimits& lim = base.limits;
  s.max_workgroup_invocations = lim.maxComputeWorkGroupInvocations;
  for (int i = 0; i < 3; ++i) {
    s.max_workgroup_size[i] = lim.maxComputeWorkGroupSize[i];
    s.max_workgroup_count[i] = lim.maxComputeWorkGroupCount[i];
  }
  s.max_push_constants_bytes = lim.maxPushConstantsSize;
  s.max_storage_buffer_range = lim.maxStorageBufferRange;
  s.max_texel_buffer_elements = lim.maxTexelBufferElements;
  s.timestamp_period_ns = lim.timestampPeriod;

  VkPhysicalDevice8BitStorageFeatures storage8{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_8BIT_STORAGE_FEATURES};
  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomic_float{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
  VkPhysicalDeviceShaderAtomicFloat2FeaturesEXT atomic_float2{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_2_FEATURES_EXT};
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  void** tail = &features.pNext;
  if (v12 || contains(exts, VK_KHR_8BIT_STORAGE_EXTENSION_NAME)) {
    *tail = &storage8;
    tail = &storage8.pNext;
  }
  const bool has_af = contains(exts, VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
  const bool has_af2 = has_af && contains(exts, VK_EXT_SHADER_ATOMIC_FLOAT_2_EXTENSION_NAME);
  if (has_af) {
    *tail = &atomic_float;
    tail = &atomic_float.pNext;
  }
  if (has_af2) {
    *tail = &atomic_float2;
    tail = &atomic_float2.pNext;
  }
  vkGetPhysicalDeviceFeatures2(pd, &features);
  s.storage_buffer_8bit = storage8.storageBuffer8BitAccess == VK_TRUE;
  s.float32_atomic_add = has_af && atomic_float.shaderBufferFloat32AtomicAdd == VK_TRUE;
  s.float32_atomic_min_max = has_af2 && atomic_float2.shaderBufferFloat32AtomicMinMax == VK_TRUE;

  std::uint32_t family_count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &family_count, nullptr);
  std::vector<VkQueueFamilyProperties> families(family_count);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &family_count, families.data());
  // The first compute family that also has timestamps; failing that, the first compute family.
  for (std::uint32_t f = 0; f < family_count; ++f) {
    if (!(families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) || families[f].queueCount == 0) continue;
    if (!s.compute_queue_family ||
        (s.timestamp_valid_bits == 0 && families[f].timestampValidBits > 0)) {
      s.compute_queue_family = f;
      s.timestamp_valid_bits = families[f].timestampValidBits;
    }
  }

  VkPhysicalDeviceMemoryProperties mem{};
  vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  for (std::uint32_t i = 0; i < mem.memoryTypeCount; ++i) {
    s.memory_types.push_back({mem.memoryTypes[i].propertyFlags, mem.memoryTypes[i].heapIndex});
  }
  for (std::uint32_t i = 0; i < mem.memoryHeapCount; ++i) {
    s.memory_heaps.push_back({mem.memoryHeaps[i].size,
                              (mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) != 0});
  }
  return s;
}

}  // namespace

Result<std::vector<DeviceSnapshot>> snapshot_devices(VkInstance instance) {
  std::uint32_t count = 0;
  VkResult r = vkEnumeratePhysicalDevices(instance, &count, nullptr);
  if (r != VK_SUCCESS && r != VK_INCOMPLETE) return vk_error("vkEnumeratePhysicalDevices", r);
  std::vector<VkPhysicalDevice> devices(count);
  r = vkEnumeratePhysicalDevices(instance, &count, devices.data());
  if (r != VK_SUCCESS && r != VK_INCOMPLETE) return vk_error("vkEnumeratePhysicalDevices", r);
  std::vector<DeviceSnapshot> out;
  for (std::uint32_t i = 0; i < count; ++i) out.push_back(snapshot_of(devices[i], i));
  return out;
}

Result<Instance> Instance::create() {
  auto parts = create_instance(false);
  if (!parts) return parts.error();
  return Instance(parts->instance);
}

Instance::~Instance() {
  if (instance_) {
    vkDestroyInstance(instance_, nullptr);
    detail::count_instance(-1);
  }
}

Result<Context> Context::create(const ContextOptions& options) {
  Context ctx;
  ctx.force_staging_ = options.force_staging;
  ctx.spirv_overrides_ = options.spirv_overrides;

  const bool layer_present = options.validation != Validation::Off && has_layer(kValidationLayer);
  if (options.validation == Validation::Required && !layer_present) {
    return make_error(std::string("the Vulkan validation layer ") + kValidationLayer +
                      " is required but not installed (apt-get install vulkan-validationlayers)");
  }
  auto parts = create_instance(layer_present);
  if (!parts) return parts.error();
  ctx.instance_ = parts->instance;

  if (layer_present) {
    if (!parts->debug_utils) {
      return make_error("the validation layer is loaded but VK_EXT_debug_utils is missing");
    }
    // Created explicitly (not only chained into instance creation) so it sees every call made
    // between now and vkDestroyInstance.
    auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(ctx.instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!create_messenger) return make_error("vkCreateDebugUtilsMessengerEXT is not available");
    VkDebugUtilsMessengerCreateInfoEXT info{
        VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                           VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    info.pfnUserCallback = on_validation_message;
    info.pUserData = ctx.log_.get();
    STEPMAP_VK_TRY(create_messenger(ctx.instance_, &info, nullptr, &ctx.messenger_));
  }

  auto devices = snapshot_devices(ctx.instance_);
  if (!devices) return devices.error();
  ctx.all_devices_ = std::move(devices.value());

  std::string selector = options.device_selector;
  if (selector.empty()) {
    if (const char* env = std::getenv("STEPMAP_DEVICE")) selector = env;
  }
  auto chosen = choose_device(ctx.all_devices_, selector);
  if (!chosen) return chosen.error();
  ctx.snapshot_ = ctx.all_devices_[*chosen];
  ctx.queue_family_ = *ctx.snapshot_.compute_queue_family;

  std::uint32_t count = 0;
  vkEnumeratePhysicalDevices(ctx.instance_, &count, nullptr);
  std::vector<VkPhysicalDevice> handles(count);
  vkEnumeratePhysicalDevices(ctx.instance_, &count, handles.data());
  if (*chosen >= count) return make_error("the chosen Vulkan device disappeared during start-up");
  ctx.physical_ = handles[*chosen];

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue_info.queueFamilyIndex = ctx.queue_family_;
  queue_info.queueCount = 1;
  queue_info.pQueuePriorities = &priority;
  VkDeviceCreateInfo device_info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  device_info.queueCreateInfoCount = 1;
  device_info.pQueueCreateInfos = &queue_info;
  // Optional features the kernels may use (decided in capabilities.cpp from the snapshot): only
  // what the snapshot says is there, so device creation cannot fail on them.
  const std::vector<std::string> optional = optional_device_extensions(ctx.snapshot_);
  std::vector<const char*> extension_names;
  for (const std::string& e : optional) extension_names.push_back(e.c_str());
  VkPhysicalDeviceShaderAtomicFloat2FeaturesEXT atomic_float2{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_2_FEATURES_EXT};
  if (ctx.snapshot_.float32_atomic_min_max) {
    atomic_float2.shaderBufferFloat32AtomicMinMax = VK_TRUE;
    device_info.pNext = &atomic_float2;
  }
  device_info.enabledExtensionCount = static_cast<std::uint32_t>(extension_names.size());
  device_info.ppEnabledExtensionNames = extension_names.empty() ? nullptr : extension_names.data();
  STEPMAP_VK_TRY(vkCreateDevice(ctx.physical_, &device_info, nullptr, &ctx.device_));
  detail::count_device(+1);
  vkGetDeviceQueue(ctx.device_, ctx.queue_family_, 0, &ctx.queue_);
  return ctx;
}

Context::Context(Context&& o) noexcept {
  *this = std::move(o);
}

Context& Context::operator=(Context&& o) noexcept {
  if (this != &o) {
    destroy();
    instance_ = std::exchange(o.instance_, VK_NULL_HANDLE);
    messenger_ = std::exchange(o.messenger_, VK_NULL_HANDLE);
    physical_ = std::exchange(o.physical_, VK_NULL_HANDLE);
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    queue_ = std::exchange(o.queue_, VK_NULL_HANDLE);
    queue_family_ = o.queue_family_;
    snapshot_ = std::move(o.snapshot_);
    all_devices_ = std::move(o.all_devices_);
    force_staging_ = o.force_staging_;
    spirv_overrides_ = std::move(o.spirv_overrides_);
    std::swap(log_, o.log_);
  }
  return *this;
}

const std::vector<std::uint32_t>* Context::spirv_override(const std::string& name) const {
  const auto it = spirv_overrides_.find(name);
  return it == spirv_overrides_.end() ? nullptr : &it->second;
}

Context::~Context() {
  destroy();
}

void Context::destroy() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    vkDestroyDevice(device_, nullptr);
    detail::count_device(-1);
    device_ = VK_NULL_HANDLE;
  }
  if (messenger_) {
    auto destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy_messenger) destroy_messenger(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_) {
    vkDestroyInstance(instance_, nullptr);
    detail::count_instance(-1);
    instance_ = VK_NULL_HANDLE;
  }
}

std::vector<std::string> Context::validation_messages() const {
  std::lock_guard<std::mutex> lock(log_->mutex);
  return log_->messages;
}

std::string Context::device_label() const {
  std::string label = snapshot_.name;
  if (!snapshot_.driver_name.empty()) label += " (" + snapshot_.driver_name + ")";
  return label;
}

}  // namespace stepmap::vk
