#include "stepmap/planner/heading_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stepmap::planner {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void HeadingField::reset(std::uint32_t blocks_x, std::uint32_t blocks_y, std::uint32_t bins,
                         std::vector<Range> ranges,
                         const std::vector<std::vector<HeadingMove>>& moves, double min_cost) {
  blocks_x_ = blocks_x;
  blocks_y_ = blocks_y;
  bins_ = bins;
  range_ = std::move(ranges);
  width_ = min_cost;
  reverse_.assign(bins, {});
  margin_ = 0;
  for (std::uint32_t from = 0; from < bins && from < moves.size(); ++from) {
    for (const HeadingMove& m : moves[from]) {
      const std::int64_t block_offset = -(std::int64_t(m.dj) * blocks_x + m.di);
      reverse_[m.to_bin].push_back({m.di, m.dj, block_offset,
                                    block_offset * bins + std::int64_t(from) - m.to_bin, m.cost,
                                    m.max_gap});
      margin_ = std::max<long>({margin_, std::abs(m.di), std::abs(m.dj)});
    }
  }
  dist_.assign(std::size_t(blocks_x) * blocks_y * bins, kInf);
  for (auto& b : buckets_) b.clear();
  next_bucket_ = 0;
  queued_ = 0;
}

void HeadingField::push(double d, std::uint32_t state) {
  // At least the bucket being settled: rounding must not put an entry behind the frontier.
  const std::size_t b = std::max(next_bucket_, static_cast<std::size_t>(d / width_));
  if (b >= buckets_.size()) buckets_.resize(b + 1);
  buckets_[b].push_back({d, state});
  ++queued_;
}

void HeadingField::seed(std::uint32_t bx, std::uint32_t by, std::uint32_t bin) {
  if (bx >= blocks_x_ || by >= blocks_y_ || bin >= bins_) return;
  const Range& r = range_[std::size_t(by) * blocks_x_ + bx];
  if (r.lo > r.hi) return;
  const std::uint32_t s = state(bx, by, bin);
  if (dist_[s] == 0) return;
  dist_[s] = 0;
  push(0, s);
}

double HeadingField::frontier() const {
  return queued_ == 0 ? kInf : static_cast<double>(next_bucket_) * width_;
}

bool HeadingField::settle_next_bucket() {
  while (next_bucket_ < buckets_.size() && buckets_[next_bucket_].empty()) ++next_bucket_;
  if (next_bucket_ >= buckets_.size()) return false;
  // Every move costs at least the bucket width, so the states of one bucket cannot shorten one
  // another's distances: each is final when its bucket is reached. An entry that no longer
  // holds its state's distance is a stale duplicate.
  // (Indexed, not held by reference: a push may grow buckets_.)
  const std::size_t cur = next_bucket_;
  for (std::size_t k = 0; k < buckets_[cur].size(); ++k) {
    const auto [d, s] = buckets_[cur][k];
    if (d != dist_[s]) continue;
    const std::uint32_t bin = s % bins_, block = s / bins_;
    const long bx = block % blocks_x_, by = block / blocks_x_;
    const Range here = range_[block];
    const bool interior = bx >= margin_ && by >= margin_ && bx + margin_ < long(blocks_x_) &&
                          by + margin_ < long(blocks_y_);
    for (const ReverseMove& m : reverse_[bin]) {
      std::size_t sb = 0;
      if (interior) {
        sb = std::size_t(std::int64_t(block) + m.block_offset);
      } else {
        const long sx = bx - m.di, sy = by - m.dj;
        if (sx < 0 || sy < 0 || sx >= long(blocks_x_) || sy >= long(blocks_y_)) continue;
        sb = std::size_t(sy) * blocks_x_ + std::size_t(sx);
      }
      const Range there = range_[sb];
      if (there.lo > there.hi) continue;  // closed
      // The gap between the two blocks' ranges of field values (<= 0 where they overlap).
      if (std::max(there.lo - here.hi, here.lo - there.hi) > m.max_gap) continue;
      const std::size_t src = std::size_t(std::int64_t(s) + m.state_offset);
      const double nd = d + m.cost;
      if (nd < dist_[src]) {
        dist_[src] = nd;
        push(nd, static_cast<std::uint32_t>(src));
      }
    }
  }
  queued_ -= buckets_[cur].size();
  buckets_[cur].clear();
  ++next_bucket_;
  return true;
}

void HeadingField::settle(double limit) {
  while (queued_ > 0 && frontier() < limit && settle_next_bucket()) {
  }
}

void HeadingField::settle_around(std::uint32_t state) {
  if (state >= dist_.size()) return;
  while (queued_ > 0 && !(dist_[state] < frontier()) && settle_next_bucket()) {
  }
  if (std::isfinite(dist_[state])) settle(1.5 * dist_[state] + 2 * width_);
}

}  // namespace stepmap::planner
