#pragma once
// Scalar oracle of shaders/device_gather.comp, the gather-peak kernel, bit for bit: for each
// invocation i, its STEPMAP_DEVICE_GATHER_CHAINS chains start at
// s_c = fmix32((i * chains + c) * START_MULTIPLIER + seed); fetch k (k < fetches) goes to chain
// c = k % chains, reads w = table[(uint64(s_c) * N) >> 32] (N = table.size()) and sets
// s_c = (s_c ^ w) * STEP_MULTIPLIER; the result is the XOR of the final s_c. All in uint32_t,
// modulo 2^32 (shaders/layouts/device_gather.h has the constants).
#include <cstdint>
#include <span>
#include <vector>

namespace stepmap::reference {

// `table` holds at least one word.
void device_gather(std::span<const std::uint32_t> table, std::uint32_t invocations,
                   std::uint32_t fetches, std::uint32_t seed, std::vector<std::uint32_t>& result);

}  // namespace stepmap::reference
