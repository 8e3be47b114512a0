#include "stepmap/kernels/device_layer.h"

#include <cstring>

namespace stepmap::kernels {

HeightMap read_float_layer(const GridSpec& grid, vk::StorageBuffer& buffer) {
  HeightMap m = HeightMap::filled(grid, 0.0f);
  std::memcpy(m.height.data(), buffer.host_bytes().data(), m.height.size() * sizeof(float));
  return m;
}

}  // namespace stepmap::kernels
