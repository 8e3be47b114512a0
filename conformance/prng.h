#pragma once
// A small portable PRNG (SplitMix64), so that a seed gives the same random case on every platform
// and compiler: std::uniform_*_distribution is not specified bit for bit. A conformance case is
// named by its kernel and seed alone.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace stepmap::conformance {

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

}  // namespace stepmap::conformance
