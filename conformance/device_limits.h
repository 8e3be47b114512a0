#pragma once
// Conformance of the two kernels that measure the device for the benchmarks' roofline:
// shaders/device_copy.comp against reference/device_copy (a copy of N words, N of every residue
// modulo the 16-byte block, into a poisoned destination: exact, and no word past N touched) and
// shaders/device_fma.comp against reference/device_fma (chains of fused multiply-adds).
//
// The FMA tolerance: relative 1e-5 per invocation's result. GLSL lets a device evaluate fma()
// unfused and reorder the final sum; with m in [0.5, 0.95], positive values and at most 512
// iterations, each rounding is damped by the next multiply, so the difference stays within a few
// float ulps (about 1e-6 relative) while a wrong iteration count or accumulator (>= 1e-3
// relative) fails.
#include <cstdint>

#include "stepmap/conformance/suite.h"

namespace stepmap::conformance {

inline constexpr double kFmaRelativeTolerance = 1e-5;

CaseResult device_copy_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult device_copy_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);
CaseResult device_fma_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
CaseResult device_fma_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options);

}  // namespace stepmap::conformance
