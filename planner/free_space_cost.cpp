#include "planner/free_space_cost.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

namespace stepmap::planner {

namespace {
constexpr float kUnreached = std::numeric_limits<float>::infinity();
}

FreeSpaceCost FreeSpaceCost::build(const RobotModel& robot, const StepCosts& costs,
                                   std::uint32_t heading_bins, double cell, double range) {
  FreeSpaceCost t;
  t.cell_ = cell;
  t.range_ = range;
  t.stance_width_ = robot.stance_width;
  t.half_ = static_cast<std::uint32_t>(std::ceil(range / cell));
  t.side_ = 2 * t.half_ + 1;
  t.bins_ = heading_bins;
  const std::size_t plane = std::size_t(t.side_) * t.side_;
  t.cost_.assign(plane * heading_bins, kUnreached);
  const double bin = 2 * std::numbers::pi / heading_bins;
  const int half = static_cast<int>(t.half_);
  // The robot's best speed: the same foot's longest advance over two steps (a step from each
  // support), so the stance advances at most half of it per step.
  double two = 0;
  for (const StepDelta& a : robot.steps) {
    for (const StepDelta& b : robot.steps) {
      const double c = std::cos(a.dtheta), s = std::sin(a.dtheta);
      const double bx = b.dx, by = -b.dy;
      two = std::max(two, std::hypot(a.dx + c * bx - s * by, a.dy + s * bx + c * by));
    }
  }
  t.cost_per_metre_ = two > 0 ? 2 * costs.step_cost / two : 0.0;

  // Backward over one step: the left foot placed last at s (a cell) came from the state of the
  // right foot placed last at s', seen mirrored, such that the library step D from s' lands the
  // right foot at mirror(s); so s' = mirror(s) o D^-1. With mirror(s) = (x, -y, -theta):
  // theta' = -theta - dtheta and p' = (x, -y) - R(theta') (dx, dy). Per heading bin and step, the
  // new bin and the offset in cells are fixed.
  struct Back {
    std::int32_t bin;
    double di, dj;
    float cost;
  };
  std::vector<Back> back(std::size_t(heading_bins) * robot.steps.size());
  for (std::uint32_t b = 0; b < heading_bins; ++b) {
    for (std::size_t k = 0; k < robot.steps.size(); ++k) {
      const StepDelta& d = robot.steps[k];
      const double theta_prev = -(b * bin) - d.dtheta;
      const long nb = std::lround(theta_prev / bin);
      const std::int32_t wrapped = static_cast<std::int32_t>(
          ((nb % static_cast<long>(heading_bins)) + heading_bins) % heading_bins);
      const double c = std::cos(theta_prev), s = std::sin(theta_prev);
      back[b * robot.steps.size() + k] = {
          wrapped, -(c * d.dx - s * d.dy) / cell, -(s * d.dx + c * d.dy) / cell,
          static_cast<float>(costs.step_cost + costs.turn_cost * std::abs(d.dtheta) +
                             costs.side_cost * std::abs(std::abs(d.dy) - robot.stance_width))};
    }
  }

  using Entry = std::pair<float, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  auto index = [&](std::uint32_t b, int i, int j) {
    return b * plane + std::size_t(j + half) * t.side_ + std::size_t(i + half);
  };
  // The goal region: the left sole within tolerance of its goal pose (the closing step is free,
  // as in the distance term).
  const double gy = robot.stance_width / 2;
  for (std::uint32_t b = 0; b < heading_bins; ++b) {
    const double theta = std::remainder(b * bin, 2 * std::numbers::pi);
    if (std::abs(theta) > costs.goal_tolerance_theta + 1e-9) continue;
    const int r = static_cast<int>(std::ceil(costs.goal_tolerance_xy / cell));
    const int j0 = static_cast<int>(std::lround(gy / cell));
    for (int j = j0 - r; j <= j0 + r; ++j) {
      for (int i = -r; i <= r; ++i) {
        if (std::hypot(i * cell, j * cell - gy) > costs.goal_tolerance_xy + 1e-9) continue;
        const std::size_t c = index(b, i, j);
        t.cost_[c] = 0;
        open.push({0.0f, static_cast<std::uint32_t>(c)});
      }
    }
  }
  while (!open.empty()) {
    const auto [g, c] = open.top();
    open.pop();
    if (g > t.cost_[c]) continue;
    ++t.reached_;
    const std::uint32_t b = static_cast<std::uint32_t>(c / plane);
    const int i = static_cast<int>(c % plane % t.side_) - half;
    const int j = static_cast<int>(c % plane / t.side_) - half;
    for (std::size_t k = 0; k < robot.steps.size(); ++k) {
      const Back& m = back[b * robot.steps.size() + k];
      const int pi = static_cast<int>(std::lround(i + m.di));
      const int pj = static_cast<int>(std::lround(-j + m.dj));
      if (pi < -half || pi > half || pj < -half || pj > half) continue;
      const std::size_t p = index(static_cast<std::uint32_t>(m.bin), pi, pj);
      const float ng = g + m.cost;
      if (ng < t.cost_[p]) {
        t.cost_[p] = ng;
        open.push({ng, static_cast<std::uint32_t>(p)});
      }
    }
  }
  return t;
}

double FreeSpaceCost::at(Foot side, const FootPose& f) const {
  if (cost_.empty()) return std::numeric_limits<double>::infinity();
  const double r = std::hypot(f.x, f.y), reliable = reliable_range();
  if (r <= reliable) return lookup(side, f.x, f.y, f.theta);
  const double k = reliable / r;
  return lookup(side, k * f.x, k * f.y, f.theta) + (r - reliable) * cost_per_metre_;
}

double FreeSpaceCost::lookup(Foot side, double x, double y_in, double theta_in) const {
  const double y = side == Foot::Left ? y_in : -y_in;
  const double theta = side == Foot::Left ? theta_in : -theta_in;
  const long i = std::lround(x / cell_), j = std::lround(y / cell_);
  const long h = static_cast<long>(half_);
  if (i < -h || i > h || j < -h || j > h) return std::numeric_limits<double>::infinity();
  const double bin = 2 * std::numbers::pi / bins_;
  long b = std::lround(theta / bin) % static_cast<long>(bins_);
  if (b < 0) b += bins_;
  return cost_[std::size_t(b) * side_ * side_ + std::size_t(j + h) * side_ + std::size_t(i + h)];
}

}  // namespace stepmap::planner
