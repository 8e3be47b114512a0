#pragma once
// Scalar oracle of shaders/device_fma.comp, the compute-peak kernel: for each invocation i, its
// STEPMAP_DEVICE_FMA_CHAINS accumulators start at a_j = float(i * chains + j) * seed_scale, take
// `iterations` rounds of a_j = std::fma(a_j, m, c) in float (one rounding each), and the result is
// ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7)) in float, the shader's order.
#include <cstdint>
#include <vector>

namespace stepmap::reference {

void device_fma(std::uint32_t invocations, std::uint32_t iterations, float m, float c,
                float seed_scale, std::vector<float>& result);

}  // namespace stepmap::reference
