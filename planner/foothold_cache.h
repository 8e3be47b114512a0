#pragma once
// Foothold results per lattice foot pose: a search generates most successors many times. Open
// addressing over a flat array; an entry belongs to the cache only while its generation is the
// current one, so forgetting everything after a goal or map change is one increment.
//
// A slot is 16 bytes, a third of a whole Foothold beside its key, so that a plan's entries stay in
// the CPU's caches: a plan after a goal move starts with the cache empty and probes it for every
// landing it tries. The height is a float (the maps' own type), the reason an index into the
// reasons seen (0: none), and the generation 16 bits, wrapping to a clear of the cache once in
// 65 535 changes.
#include <cstdint>
#include <vector>

#include "stepmap/planner/growth_budget.h"
#include "stepmap/planner/stance_key.h"
#include "stepmap/planner/terrain.h"

namespace stepmap::planner {

class FootholdCache {
 public:
  // The foothold of lattice key `key`, from compute() when it is not cached. Doubling rehashes
  // the whole cache; while a search's budget is set (set_growth_budget) it happens only where the
  // budget places it before the stop, else the cache may fill to 7/8 and beyond that a foothold is
  // computed and not kept.
  template <class Compute>
  Foothold get(std::uint64_t key, Compute&& compute) {
    if (2 * (count_ + 1) > slots_.size()) {
      bool grown = true;
      if (budget_)
        grown = budget_->grow(growth_s_, [this] { grow(); });
      else
        grow();
      if (!grown && 8 * (count_ + 1) > 7 * slots_.size()) return compute();
    }
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = StanceKeyHash::mix(key) & mask;
    while (slots_[i].generation == generation_) {
      const Slot& e = slots_[i];
      if (e.key == key)
        return {(e.flags & 1) != 0, double(e.z), reasons_[e.reason], (e.flags & 2) != 0};
      i = (i + 1) & mask;
    }
    const Foothold fh = compute();
    insert(i, key, fh);
    return fh;
  }
  void prefetch(std::uint64_t key) const {
    if (!slots_.empty()) __builtin_prefetch(&slots_[StanceKeyHash::mix(key) & (slots_.size() - 1)]);
  }
  void forget();
  // Growth only where `budget` places it, from now on; null: at any time. The budget must outlive
  // its use here.
  void set_growth_budget(const GrowthBudget* budget) { budget_ = budget; }

 private:
  struct Slot {
    std::uint64_t key = 0;
    float z = 0;
    std::uint16_t generation = 0;  // 0: never used
    std::uint8_t flags = 0;        // bit 0: ok, bit 1: uneven
    std::uint8_t reason = 0;
  };
  static_assert(sizeof(Slot) == 16, "four slots to a cache line");
  void grow();  // doubles, keeping the current generation's entries
  void insert(std::size_t slot, std::uint64_t key, const Foothold& fh);

  std::vector<Slot> slots_;
  std::vector<const char*> reasons_{nullptr};  // the reasons Terrain gives
  std::size_t count_ = 0;
  std::uint16_t generation_ = 1;
  const GrowthBudget* budget_ = nullptr;
  double growth_s_ = 0;  // how long the last doubling under a budget took
};

}  // namespace stepmap::planner
