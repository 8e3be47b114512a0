#include "stepmap/reference/device_copy.h"

namespace stepmap::reference {

void device_copy(std::span<const std::uint32_t> src, std::span<std::uint32_t> dst) {
  for (std::size_t i = 0; i < src.size() && i < dst.size(); ++i) dst[i] = src[i];
}

}  // namespace stepmap::reference
