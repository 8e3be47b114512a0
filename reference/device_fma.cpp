#include "stepmap/reference/device_fma.h"

#include <array>
#include <cmath>

#include "stepmap/shaders/layouts/device_fma.h"

namespace stepmap::reference {

void device_fma(std::uint32_t invocations, std::uint32_t iterations, float m, float c,
                float seed_scale, std::vector<float>& result) {
  constexpr std::uint32_t kChains = STEPMAP_DEVICE_FMA_CHAINS;
  static_assert(kChains == 8, "the sum below is written for 8 accumulators");
  result.assign(invocations, 0.0f);
  for (std::uint32_t i = 0; i < invocations; ++i) {
    std::array<float, kChains> a{};
    for (std::uint32_t j = 0; j < kChains; ++j)
      a[j] = static_cast<float>(i * kChains + j) * seed_scale;
    for (std::uint32_t k = 0; k < iterations; ++k) {
      for (float& x : a) x = std::fma(x, m, c);
    }
    result[i] = ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
  }
}

}  // namespace stepmap::reference
