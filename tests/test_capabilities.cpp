// Device and memory choice are pure functions over snapshots: tested here with hand-built
// devices, no GPU needed.
#include <gtest/gtest.h>

#include "stepmap/kernels/scatter_max_heights.h"
#include "stepmap/kernels/warp_ground.h"
#include "stepmap/runtime/capabilities.h"

namespace stepmap::vk {
namespace {

DeviceSnapshot device(std::uint32_t index, const std::string& name, DeviceType type) {
  DeviceSnapshot d;
  d.index = index;
  d.name = name;
  d.type = type;
  d.api_version = (1u << 22) | (3u << 12);
  d.compute_queue_family = 0;
  d.timestamp_valid_bits = 64;
  d.subgroup_size = 32;
  d.max_workgroup_invocations = 1024;
  d.max_workgroup_size[0] = d.max_workgroup_size[1] = 1024;
  d.max_workgroup_size[2] = 64;
  d.max_workgroup_count[0] = d.max_workgroup_count[1] = d.max_workgroup_count[2] = 65535;
  d.max_push_constants_bytes = 256;
  d.max_storage_buffer_range = 1ull << 30;
  d.memory_types = {{kDeviceLocal | kHostVisible | kHostCoherent, 0}};
  d.memory_heaps = {{1ull << 30, true}};
  return d;
}

TEST(ScatterPath, NativeOnlyWhereTheDeviceHasFloatMinMaxAtomics) {
  DeviceSnapshot plain = device(0, "old GPU", DeviceType::DiscreteGpu);
  DeviceSnapshot with = device(1, "new GPU", DeviceType::DiscreteGpu);
  with.float32_atomic_min_max = true;
  EXPECT_EQ(*kernels::choose_scatter_path(plain, kernels::ScatterRequest::Auto),
            kernels::ScatterPath::OrderedUint);
  EXPECT_EQ(*kernels::choose_scatter_path(with, kernels::ScatterRequest::Auto),
            kernels::ScatterPath::NativeFloat);
  EXPECT_EQ(*kernels::choose_scatter_path(with, kernels::ScatterRequest::Portable),
            kernels::ScatterPath::OrderedUint);
  EXPECT_EQ(*kernels::choose_scatter_path(with, kernels::ScatterRequest::Native),
            kernels::ScatterPath::NativeFloat);
  auto refused = kernels::choose_scatter_path(plain, kernels::ScatterRequest::Native);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("VK_EXT_shader_atomic_float2"), std::string::npos);
  EXPECT_NE(refused.message().find("old GPU"), std::string::npos);
  // The extensions to enable follow the snapshot, the dependency first.
  EXPECT_TRUE(optional_device_extensions(plain).empty());
  EXPECT_EQ(
      optional_device_extensions(with),
      (std::vector<std::string>{"VK_EXT_shader_atomic_float", "VK_EXT_shader_atomic_float2"}));
}

TEST(ChooseDevice, PrefersDiscreteThenIntegratedThenCpu) {
  std::vector<DeviceSnapshot> ds = {device(0, "llvmpipe", DeviceType::Cpu),
                                    device(1, "Intel UHD", DeviceType::IntegratedGpu),
                                    device(2, "NVIDIA H100", DeviceType::DiscreteGpu)};
  EXPECT_EQ(*choose_device(ds, ""), 2u);
  ds.pop_back();
  EXPECT_EQ(*choose_device(ds, ""), 1u);
  ds.pop_back();
  EXPECT_EQ(*choose_device(ds, ""), 0u);
}

TEST(ChooseDevice, SelectorByIndexOrNameSubstring) {
  std::vector<DeviceSnapshot> ds = {device(0, "llvmpipe (LLVM 15)", DeviceType::Cpu),
                                    device(1, "NVIDIA H100", DeviceType::DiscreteGpu)};
  EXPECT_EQ(*choose_device(ds, "0"), 0u);
  EXPECT_EQ(*choose_device(ds, "LLVMPIPE"), 0u);
  EXPECT_EQ(*choose_device(ds, "h100"), 1u);
  auto none = choose_device(ds, "radeon");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("llvmpipe"), std::string::npos);  // lists what exists
  EXPECT_FALSE(choose_device(ds, "7").ok());
}

TEST(ChooseDevice, SaysWhyEachDeviceWasRejected) {
  auto no_compute = device(0, "display-only", DeviceType::DiscreteGpu);
  no_compute.compute_queue_family.reset();
  auto old = device(1, "old-gpu", DeviceType::IntegratedGpu);
  old.api_version = 1u << 22;  // Vulkan 1.0
  auto tiny = device(2, "tiny", DeviceType::Cpu);
  tiny.max_push_constants_bytes = 64;
  std::vector<DeviceSnapshot> ds = {no_compute, old, tiny};
  auto r = choose_device(ds, "");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("display-only"), std::string::npos);
  EXPECT_NE(r.message().find("no compute queue"), std::string::npos);
  EXPECT_NE(r.message().find("1.0.0"), std::string::npos);
  EXPECT_NE(r.message().find("push constants"), std::string::npos);
  // A usable device among rejected ones is still found; the rejected best-typed one is skipped.
  ds.push_back(device(3, "llvmpipe", DeviceType::Cpu));
  EXPECT_EQ(*choose_device(ds, ""), 3u);
  // Explicitly selecting an unusable device is an error naming why.
  auto sel = choose_device(ds, "old-gpu");
  ASSERT_FALSE(sel.ok());
  EXPECT_NE(sel.message().find("1.0.0"), std::string::npos);
}

TEST(ChooseDevice, NoDevicesNamesThePackageToInstall) {
  auto r = choose_device({}, "");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("mesa-vulkan-drivers"), std::string::npos);
}

TEST(ChooseMemory, LavapipeSingleTypeIsMappedDirectly) {
  const std::vector<MemoryType> types = {
      {kDeviceLocal | kHostVisible | kHostCoherent | kHostCached, 0}};
  auto m = choose_memory_type(types, 0x1, MemoryUse::Device);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->type_index, 0u);
  EXPECT_TRUE(m->host_mappable);
  EXPECT_FALSE(needs_staging(*m, false));
  EXPECT_TRUE(needs_staging(*m, true));  // the test option
}

TEST(ChooseMemory, DiscreteGpuStagesThroughHostMemory) {
  // A typical discrete card without resizable BAR: VRAM (device-local only), system RAM
  // (host-visible + coherent), system RAM cached.
  const std::vector<MemoryType> types = {{kDeviceLocal, 0},
                                         {kHostVisible | kHostCoherent, 1},
                                         {kHostVisible | kHostCoherent | kHostCached, 1}};
  auto dev = choose_memory_type(types, 0x7, MemoryUse::Device);
  ASSERT_TRUE(dev.ok());
  EXPECT_EQ(dev->type_index, 0u);
  EXPECT_TRUE(needs_staging(*dev, false));
  EXPECT_EQ(choose_memory_type(types, 0x7, MemoryUse::Upload)->type_index, 1u);
  EXPECT_EQ(choose_memory_type(types, 0x7, MemoryUse::Readback)->type_index, 2u);
  // With resizable BAR the device-local + host-visible type wins for kernel buffers.
  auto bar = types;
  bar.push_back({kDeviceLocal | kHostVisible | kHostCoherent, 0});
  auto d2 = choose_memory_type(bar, 0xF, MemoryUse::Device);
  EXPECT_EQ(d2->type_index, 3u);
  EXPECT_FALSE(needs_staging(*d2, false));
  // ... but uploads still prefer plain system memory.
  EXPECT_EQ(choose_memory_type(bar, 0xF, MemoryUse::Upload)->type_index, 1u);
}

TEST(ChooseMemory, RespectsAllowedTypeBitsAndFailsClearly) {
  const std::vector<MemoryType> types = {{kDeviceLocal, 0}, {kHostVisible | kHostCoherent, 1}};
  EXPECT_EQ(choose_memory_type(types, 0x2, MemoryUse::Device)->type_index, 1u);
  auto r = choose_memory_type(types, 0x1, MemoryUse::Readback);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("readback"), std::string::npos);
  const std::vector<MemoryType> protected_only = {{kDeviceLocal | kProtected, 0}};
  EXPECT_FALSE(choose_memory_type(protected_only, 0x1, MemoryUse::Device).ok());
}

TEST(WarpConfig, FitsDeviceLimits) {
  auto d = device(0, "small", DeviceType::IntegratedGpu);
  d.max_workgroup_invocations = 32;
  d.max_workgroup_size[0] = 8;
  const auto c = kernels::choose_warp_ground_config(d);
  EXPECT_LE(c.workgroup_x, 8u);
  EXPECT_LE(c.workgroup_x * c.workgroup_y, 32u);
  EXPECT_TRUE(kernels::validate(c, d).ok());
  EXPECT_FALSE(kernels::validate(kernels::WarpGroundConfig{64, 64, std::nullopt}, d).ok());
  EXPECT_FALSE(kernels::validate(kernels::WarpGroundConfig{8, 0, std::nullopt}, d).ok());
  EXPECT_FALSE(c.image_layout.has_value()) << "the layout is the camera's and the grid's";
}

// The image goes up as RGBX8 only where the grid has more cells than the image has pixels.
TEST(WarpConfig, ImageLayoutFollowsCellsPerPixel) {
  using kernels::WarpImageLayout;
  const auto grid = [](std::uint32_t w, std::uint32_t h) {
    return GridSpec{0, 0, 0.01, w, h};
  };
  EXPECT_EQ(kernels::choose_warp_image_layout(640, 480, grid(400, 400)), WarpImageLayout::kRgb8);
  EXPECT_EQ(kernels::choose_warp_image_layout(640, 480, grid(640, 480)), WarpImageLayout::kRgb8);
  EXPECT_EQ(kernels::choose_warp_image_layout(640, 480, grid(641, 480)), WarpImageLayout::kRgbx8);
  EXPECT_EQ(kernels::choose_warp_image_layout(640, 480, grid(1000, 1000)), WarpImageLayout::kRgbx8);
  EXPECT_EQ(kernels::choose_warp_image_layout(1280, 720, grid(1000, 1000)),
            WarpImageLayout::kRgbx8);
  EXPECT_EQ(kernels::choose_warp_image_layout(1920, 1080, grid(1000, 1000)),
            WarpImageLayout::kRgb8);
}

}  // namespace
}  // namespace stepmap::vk
