#pragma once
// The time a search may spend growing its tables. Growing a table copies it and faults in twice
// its pages, which at a large search's sizes is a sizeable part of a step cycle: a growth that
// would not be done before the search's stop is refused, and the search ends or does without.
#include <functional>
#include <utility>

namespace stepmap::planner {

using Clock = std::function<double()>;  // seconds, monotonic

// Whether a table that last doubled in `last_growth_s` may double again now and be done before
// `stop_at` (clock seconds). A doubling copies twice what the last one did and faults in twice the
// pages, so it is predicted at 2.5 times the last plus 0.2 ms.
inline bool growth_fits(double now, double stop_at, double last_growth_s) {
  return now + 2.5 * last_growth_s + 2e-4 <= stop_at;
}

class GrowthBudget {
 public:
  // From `t0` on `clock`, growth must be done by t0 + `stop_after` (infinity: any time).
  GrowthBudget(Clock clock, double t0, double stop_after)
      : clock_(std::move(clock)), t0_(t0), stop_after_(stop_after) {}
  // Runs grow() when a doubling predicted from `last_growth_s` fits, and records how long it
  // took there; false (nothing run) when it does not.
  template <class Grow>
  bool grow(double& last_growth_s, Grow&& grow) const {
    const double now = clock_();
    if (!growth_fits(now - t0_, stop_after_, last_growth_s)) return false;
    grow();
    last_growth_s = clock_() - now;
    return true;
  }
  // Whether the stop has passed.
  bool past_stop() const { return clock_() - t0_ > stop_after_; }
  double stop_at() const { return t0_ + stop_after_; }  // clock seconds

 private:
  Clock clock_;
  double t0_, stop_after_;
};

}  // namespace stepmap::planner
