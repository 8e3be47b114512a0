#pragma once
// A search state's identity and its hash: the last-placed foot's lattice key with the support bit
// (a), and the other foot's key when whole stances are states (b).
#include <cstddef>
#include <cstdint>

namespace stepmap::planner {

struct StanceKey {
  std::uint64_t a = 0, b = 0;
  bool operator==(const StanceKey& o) const { return a == o.a && b == o.b; }
};

struct StanceKeyHash {
  // The splitmix64 finaliser over both words: open-addressing tables index by the low bits, and a
  // plain multiply leaves those depending on the low bits of x alone (every state in a lattice
  // column would share a probe chain).
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::size_t operator()(const StanceKey& k) const {
    return mix(k.a ^ mix(k.b + 0x9E3779B97F4A7C15ull));
  }
};

}  // namespace stepmap::planner
