#pragma once
// What the depth path's kernels share about a grid layer on the device (the frame grid's and the
// global height map's): one 32-bit word a cell, rows unpadded, the layer padded to a multiple of
// kCellsPerMergeInvocation cells so that the merge moves 4 cells per 16-byte access; and the
// workgroup size of the kernels that walk pixels, points or cells.
#include <vulkan/vulkan.h>

#include <cstdint>

#include "stepmap/core/grid_spec.h"
#include "stepmap/core/height_map.h"
#include "stepmap/runtime/buffer.h"

namespace stepmap::kernels {

// One invocation per pixel, point or group of cells, 64 per workgroup (8 llvmpipe lanes x 8; any
// GPU's warp or wave divides it).
inline constexpr std::uint32_t kDepthWorkgroup = 64;
inline constexpr std::uint32_t kCellsPerMergeInvocation = 4;
inline VkDeviceSize layer_bytes(const GridSpec& grid) {
  const VkDeviceSize cells = grid.cell_count();
  return (cells + kCellsPerMergeInvocation - 1) / kCellsPerMergeInvocation *
         kCellsPerMergeInvocation * 4;
}

// A float layer as a height map, after its download.
HeightMap read_float_layer(const GridSpec& grid, vk::StorageBuffer& buffer);

}  // namespace stepmap::kernels
