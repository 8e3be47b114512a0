#pragma once
// A small portable PRNG (SplitMix64) so random test inputs are the same on every platform and
// compiler for a given seed; std::uniform_*_distribution is not specified bit-for-bit.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace stepmap::test {

class Prng {
 public:
  explicit Prng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>(uniform() * n) % n; }
  std::uint8_t byte() { return static_cast<std::uint8_t>(next() >> 56); }
  // A standard normal by Box-Muller (one draw of the pair).
  double normal() {
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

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
