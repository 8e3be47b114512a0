#include "stepmap/planner/foothold_cache.h"

#include <algorithm>

namespace stepmap::planner {

void FootholdCache::forget() {
  count_ = 0;
  if (++generation_ == 0) {  // wrapped: every stale entry must read as unused again
    std::fill(slots_.begin(), slots_.end(), Slot{});
    generation_ = 1;
  }
}

void FootholdCache::grow() {
  std::vector<Slot> old(std::max<std::size_t>(1u << 12, 2 * slots_.size()));
  old.swap(slots_);
  const std::size_t mask = slots_.size() - 1;
  for (const Slot& e : old) {
    if (e.generation != generation_) continue;
    std::size_t i = StanceKeyHash::mix(e.key) & mask;
    while (slots_[i].generation == generation_) i = (i + 1) & mask;
    slots_[i] = e;
  }
}

void FootholdCache::insert(std::size_t slot, std::uint64_t key, const Foothold& fh) {
  std::size_t reason = 0;
  while (reason < reasons_.size() && reasons_[reason] != fh.reason) ++reason;
  if (reason == reasons_.size()) {
    if (reason > 255) return;  // never: Terrain has a handful of reasons
    reasons_.push_back(fh.reason);
  }
  slots_[slot] = {key, static_cast<float>(fh.z), generation_,
                  static_cast<std::uint8_t>((fh.ok ? 1 : 0) | (fh.uneven ? 2 : 0)),
                  static_cast<std::uint8_t>(reason)};
  ++count_;
}

}  // namespace stepmap::planner
