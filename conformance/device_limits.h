#pragma once
// Conformance of the three kernels that measure the device for the benchmarks' roofline:
// shaders/device_copy.comp against reference/device_copy (a copy of N words, N of every residue
// modulo the 16-byte block, into a poisoned destination: exact, and no word past N touched),
// shaders/device_fma.comp against reference/device_fma (chains of fused multiply-adds) and
// shaders/device_gather.comp against reference/device_gather (chains of texel fetches at
// data-dependent indices into a random table of 1 to 2^20 words: integer arithmetic, so bit-exact).
//
// The FMA tolerance: half the cases are exact (m = 1, c and the seed scale powers of two: no
// value needs more than 22 significant bits, so nothing rounds, fused or not, in any order) and
// must agree bit for bit, so a wrong iteration count or accumulator fails them. The other half
// round: relative 1e-5 per invocation's result, since GLSL lets a device evaluate fma() unfused
// and reorder the final sum; with m in [0.5, 0.95], positive values and at most 512 iterations
// each rounding is damped by the next multiply, and the difference stays within a few float ulps.
#include <cstdint>

#include "stepmap/conformance/suite.h"

namespace stepmap::conformance {

inline constexpr double kFmaRelativeTolerance = 1e-5;

CaseResult device_copy_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult device_copy_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);
CaseResult device_fma_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult device_fma_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);
CaseResult device_gather_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult device_gather_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);

}  // namespace stepmap::conformance
