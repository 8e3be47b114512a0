#include "stepmap/reference/device_gather.h"

#include <array>

#include "stepmap/shaders/layouts/device_gather.h"

namespace stepmap::reference {

namespace {

// MurmurHash3's 32-bit finaliser.
std::uint32_t fmix32(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h;
}

}  // namespace

void device_gather(std::span<const std::uint32_t> table, std::uint32_t invocations,
                   std::uint32_t fetches, std::uint32_t seed, std::vector<std::uint32_t>& result) {
  constexpr std::uint32_t kChains = STEPMAP_DEVICE_GATHER_CHAINS;
  const auto words = static_cast<std::uint64_t>(table.size());
  result.assign(invocations, 0u);
  if (table.empty()) return;
  for (std::uint32_t i = 0; i < invocations; ++i) {
    std::array<std::uint32_t, kChains> s{};
    for (std::uint32_t c = 0; c < kChains; ++c)
      s[c] = fmix32((i * kChains + c) * STEPMAP_DEVICE_GATHER_START_MULTIPLIER + seed);
    for (std::uint32_t k = 0; k < fetches; ++k) {
      std::uint32_t& x = s[k % kChains];
      const std::uint32_t w = table[static_cast<std::size_t>((x * words) >> 32)];
      x = (x ^ w) * STEPMAP_DEVICE_GATHER_STEP_MULTIPLIER;
    }
    std::uint32_t out = 0;
    for (const std::uint32_t x : s) out ^= x;
    result[i] = out;
  }
}

}  // namespace stepmap::reference
