#pragma once
// The tables of a best-first search, kept from one search to the next: a search neither frees
// megabytes after its deadline nor allocates them again on the next call.
//
// StateIndex: open addressing from a state's key to its node, with the node's g and closed flag
// beside the id, so that probing a successor touches the slot alone. A slot is live only while
// its generation is the current one: a new search, and each doubling, takes the next generation
// (64 bits: the stamps never wrap). OpenList: the open list as a binary min-heap.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace stepmap::planner {

template <class Key, class KeyHash>
class StateIndex {
 public:
  struct Slot {
    Key key{};
    double g = 0;
    std::uint64_t generation = 0;  // 0: never used
    std::uint32_t id = 0;
    bool closed = false;
  };

  // A new search: an empty index on its first 4096 slots (a small search stays in cache however
  // large an earlier one made the buffer).
  void begin() {
    size_ = kInitial;
    if (slots_.size() < size_) slots_.resize(size_);
    generation_ = ++stamp_;
  }
  // The slot of `k`, or the free slot where it would go.
  Slot& find(const Key& k) {
    const std::size_t mask = size_ - 1;
    std::size_t s = KeyHash{}(k)&mask;
    while (slots_[s].generation == generation_ && !(slots_[s].key == k)) s = (s + 1) & mask;
    return slots_[s];
  }
  bool live(const Slot& s) const { return s.generation == generation_; }
  void set(Slot& s, const Key& k, double g, std::uint32_t id) {
    s = {k, g, generation_, id, false};
  }
  void prefetch(const Key& k) const { __builtin_prefetch(&slots_[KeyHash{}(k) & (size_ - 1)]); }
  std::size_t size() const { return size_; }
  // Doubles the index, moving the live slots into the spare buffer under the next generation.
  void grow() {
    const std::uint64_t from = generation_;
    generation_ = ++stamp_;
    const std::size_t old_size = size_;
    size_ *= 2;
    if (spare_.size() < size_) spare_.resize(size_);
    spare_.swap(slots_);
    for (std::size_t i = 0; i < old_size; ++i) {
      if (spare_[i].generation != from) continue;
      Slot e = spare_[i];
      e.generation = generation_;
      find(e.key) = e;
    }
  }

 private:
  static constexpr std::size_t kInitial = 1u << 12;
  std::vector<Slot> slots_, spare_;
  std::size_t size_ = kInitial;
  std::uint64_t generation_ = 0, stamp_ = 0;
};

// OPEN ordered by f, ties to the larger g: on the plateaus of equal f that a lattice has
// everywhere, the deeper state is the one nearer the goal.
struct OpenEntry {
  double f, g;
  std::uint64_t id;
  bool operator>(const OpenEntry& o) const { return f > o.f || (f == o.f && g < o.g); }
};

class OpenList {
 public:
  void clear() { heap_.clear(); }
  bool empty() const { return heap_.empty(); }
  std::size_t size() const { return heap_.size(); }
  bool full() const { return heap_.size() == heap_.capacity(); }
  void grow() { heap_.reserve(std::max<std::size_t>(1u << 12, 2 * heap_.capacity())); }
  void push(const OpenEntry& e) {
    heap_.push_back(e);
    std::push_heap(heap_.begin(), heap_.end(), std::greater<OpenEntry>{});
  }
  OpenEntry pop() {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<OpenEntry>{});
    const OpenEntry top = heap_.back();
    heap_.pop_back();
    return top;
  }
  auto begin() const { return heap_.begin(); }
  auto end() const { return heap_.end(); }

 private:
  std::vector<OpenEntry> heap_;
};

}  // namespace stepmap::planner
