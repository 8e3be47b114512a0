#pragma once
// The tests' random numbers: conformance/prng.h's generator, and the seeds a test runs with.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "stepmap/conformance/prng.h"

namespace stepmap::test {

using conformance::Prng;

// Fixed regression seeds plus one fresh seed per run (STEPMAP_TEST_SEED overrides it, to replay a
// failure). Every seed used is printed by the tests that use them.
inline std::vector<std::uint64_t> test_seeds(std::vector<std::uint64_t> fixed) {
  std::uint64_t fresh = 0;
  if (const char* env = std::getenv("STEPMAP_TEST_SEED")) {
    fresh = std::strtoull(env, nullptr, 0);
  } else {
    fresh = static_cast<std::uint64_t>(
        std::chrono::high_resolution_clock::now().time_since_epoch().count());
  }
  fixed.push_back(fresh);
  return fixed;
}

}  // namespace stepmap::test
