#include "stepmap/loop/planner_view.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <utility>

#include "stepmap/planner/geometry.h"

namespace stepmap::loop {

namespace {

// The soles stand_on_soles frees: as measured and as the planner snaps them, with their heights.
std::array<std::pair<planner::FootPose, double>, 4> freed_soles(
    const planner::PlannerOptions& options, const Soles& measured) {
  const double q = options.lattice_xy, bin = 2 * std::numbers::pi / options.heading_bins;
  std::array<std::pair<planner::FootPose, double>, 4> soles;
  for (std::size_t f = 0; f < 2; ++f) {
    const planner::FootPose& p = measured.pose[f];
    soles[f] = {p, measured.z[f]};
    soles[f + 2] = {
        {std::round(p.x / q) * q, std::round(p.y / q) * q, std::round(p.theta / bin) * bin},
        measured.z[f]};
  }
  return soles;
}

template <class Visit>
void for_each_sole_cell(const RobotModel& robot, const planner::PlannerOptions& options,
                        const Soles& measured, const GridSpec& g, Visit&& visit) {
  for (const auto& [pose, z] : freed_soles(options, measured)) {
    const auto corners = planner::foot_corners(pose, robot.foot_length, robot.foot_width);
    const std::vector<planner::Vec2> sole(corners.begin(), corners.end());
    planner::for_each_covered_cell(g, sole, [&](std::uint32_t i, std::uint32_t j) {
      visit(i, j, z);
      return true;
    });
  }
}

bool same_soles(const Soles& a, const Soles& b) {
  for (std::size_t f = 0; f < 2; ++f) {
    if (a.pose[f].x != b.pose[f].x || a.pose[f].y != b.pose[f].y ||
        a.pose[f].theta != b.pose[f].theta || a.z[f] != b.z[f])
      return false;
  }
  return true;
}

// Cells within `margin` of a cell, as inflate_occupied grows an obstacle.
std::vector<std::array<int, 2>> margin_disk(double margin, double resolution) {
  std::vector<std::array<int, 2>> disk;
  if (!(margin > 0)) return disk;
  const int r = static_cast<int>(std::ceil(margin / resolution));
  for (int dj = -r; dj <= r; ++dj) {
    for (int di = -r; di <= r; ++di) {
      if (std::hypot(di, dj) * resolution > margin + 1e-9) continue;
      disk.push_back({di, dj});
    }
  }
  return disk;
}

std::uint32_t margin_cells(double margin, double resolution) {
  return margin > 0 ? static_cast<std::uint32_t>(std::ceil(margin / resolution)) : 0;
}

}  // namespace

void stand_on_soles(const RobotModel& robot, const planner::PlannerOptions& options,
                    const Soles& measured, OccupancyGrid& occupancy, HeightMap* heights) {
  const GridSpec& g = occupancy.grid;
  for_each_sole_cell(robot, options, measured, g, [&](std::uint32_t i, std::uint32_t j, double z) {
    const std::size_t cell = g.index(i, j);
    occupancy.cells[cell] = kOccFree;
    if (heights && cell < heights->height.size()) heights->height[cell] = static_cast<float>(z);
  });
}

Status make_planner_view(const PlannerViewSettings& settings, const RobotModel& robot,
                         const planner::PlannerOptions& options, const OccupancyGrid& occupancy,
                         const HeightMap* heights, const Soles& soles, double margin,
                         OccupancyGrid& view_occupancy, HeightMap& view_heights) {
  if (heights &&
      (!(heights->grid == occupancy.grid) || heights->height.size() != occupancy.cells.size()))
    return make_error("the planner's view: the height map is not on the occupancy grid's grid");
  view_occupancy = occupancy;
  if (settings.unknown_is_free) {
    for (std::int8_t& c : view_occupancy.cells) {
      if (c == kOccUnknown) c = kOccFree;
    }
  }
  if (heights) {
    view_heights = *heights;
    // A height no sensor has measured is the floor's, as an unseen cell is open floor.
    for (float& h : view_heights.height) {
      if (!std::isfinite(h)) h = 0.0f;
    }
    for (std::size_t c = 0; c < view_occupancy.cells.size(); ++c) {
      if (view_heights.height[c] > settings.tall_m) view_occupancy.cells[c] = kOccOccupied;
    }
  } else {
    view_heights = HeightMap{};
  }
  inflate_occupied(view_occupancy, margin);
  stand_on_soles(robot, options, soles, view_occupancy, heights ? &view_heights : nullptr);
  return ok_status();
}

PlannerView::PlannerView(PlannerViewSettings settings, RobotModel robot,
                         planner::PlannerOptions options)
    : settings_(std::move(settings)), robot_(std::move(robot)), options_(options) {}

Status PlannerView::update(const OccupancyGrid& occupancy, const HeightMap* heights,
                           const Soles& soles) {
  const GridSpec& g = occupancy.grid;
  if (heights && (!(heights->grid == g) || heights->height.size() != occupancy.cells.size()))
    return make_error("the planner's view: the height map is not on the occupancy grid's grid");
  if (occupancy.cells.size() != g.cell_count())
    return make_error("the planner's view: the occupancy grid's cells do not fill its grid");
  if (!started_) {
    occupancy_ = occupancy;
    heights_ = heights ? *heights : HeightMap{};
    with_heights_ = heights != nullptr;
    soles_ = soles;
    soles_box_ = sole_cells(soles);
    layers_.assign(settings_.margins.size(), Layer{});
    started_ = true;
    return ok_status();
  }
  if (!(g == occupancy_.grid) || (heights != nullptr) != with_heights_)
    return make_error("the planner's view: the maps are not on the grids of the first frame");
  CellBox changed;
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const std::size_t c = g.index(i, j);
      bool differs = occupancy_.cells[c] != occupancy.cells[c];
      // Bitwise, so that an unknown (NaN) height staying unknown is no change.
      if (heights && std::bit_cast<std::uint32_t>(heights_.height[c]) !=
                         std::bit_cast<std::uint32_t>(heights->height[c]))
        differs = true;
      if (differs) changed.add(i, j);
    }
  }
  occupancy_.cells = occupancy.cells;
  if (heights) heights_.height = heights->height;
  CellBox moved;
  if (!same_soles(soles, soles_)) {
    const CellBox now = sole_cells(soles);
    moved = soles_box_;
    moved.add(now);
    soles_ = soles;
    soles_box_ = now;
  }
  for (std::size_t m = 0; m < layers_.size(); ++m) {
    layers_[m].stale.add(changed.grown(margin_cells(settings_.margins[m], g.resolution), g));
    layers_[m].stale.add(moved);
  }
  return ok_status();
}

PlannerView::Taken PlannerView::take(std::size_t m) {
  Layer& layer = layers_.at(m);
  const GridSpec& g = occupancy_.grid;
  CellBox changed = layer.stale;
  if (!layer.made) {
    layer.occupancy = occupancy_;
    layer.heights = heights_;
    changed = CellBox::all(g);
    layer.made = true;
  }
  if (!changed.empty()) redo(layer, settings_.margins[m], changed);
  layer.stale = {};
  if (last_taken_ != m) changed = CellBox::all(g);
  last_taken_ = m;
  return {&layer.occupancy, with_heights_ ? &layer.heights : nullptr, changed};
}

void PlannerView::redo(Layer& layer, double margin, const CellBox& box) const {
  const GridSpec& g = occupancy_.grid;
  // A cell as the view sees it before the margin: unseen is floor (if so set), tall is obstacle.
  auto base = [&](std::size_t c, float& height) {
    std::int8_t o = occupancy_.cells[c];
    if (settings_.unknown_is_free && o == kOccUnknown) o = kOccFree;
    height = 0.0f;
    if (with_heights_) {
      // A height no sensor has measured is the floor's, as an unseen cell is open floor.
      height = std::isfinite(heights_.height[c]) ? heights_.height[c] : 0.0f;
      if (height > settings_.tall_m) o = kOccOccupied;
    }
    return o;
  };
  for (std::uint32_t j = box.j0; j <= box.j1; ++j) {
    for (std::uint32_t i = box.i0; i <= box.i1; ++i) {
      const std::size_t c = g.index(i, j);
      float height = 0.0f;
      layer.occupancy.cells[c] = base(c, height);
      if (with_heights_) layer.heights.height[c] = height;
    }
  }
  // The obstacles within the margin of the box grow into it.
  const auto disk = margin_disk(margin, g.resolution);
  if (!disk.empty()) {
    const CellBox reach = box.grown(margin_cells(margin, g.resolution), g);
    for (std::uint32_t j = reach.j0; j <= reach.j1; ++j) {
      for (std::uint32_t i = reach.i0; i <= reach.i1; ++i) {
        float height = 0.0f;
        if (base(g.index(i, j), height) != kOccOccupied) continue;
        for (const auto& [di, dj] : disk) {
          const long ii = static_cast<long>(i) + di, jj = static_cast<long>(j) + dj;
          if (ii < box.i0 || jj < box.j0 || ii > box.i1 || jj > box.j1) continue;
          layer.occupancy
              .cells[g.index(static_cast<std::uint32_t>(ii), static_cast<std::uint32_t>(jj))] =
              kOccOccupied;
        }
      }
    }
  }
  stand_on_soles(robot_, options_, soles_, layer.occupancy,
                 with_heights_ ? &layer.heights : nullptr);
}

std::array<double, 2> PlannerView::sole_step() const {
  std::array<double, 2> step{std::nan(""), std::nan("")};
  if (!started_ || !with_heights_) return step;
  const GridSpec& g = occupancy_.grid;
  for (std::size_t f = 0; f < 2; ++f) {
    const auto corners =
        planner::foot_corners(soles_.pose[f], robot_.foot_length, robot_.foot_width);
    const std::vector<planner::Vec2> sole(corners.begin(), corners.end());
    std::vector<float> known;
    planner::for_each_covered_cell(g, sole, [&](std::uint32_t i, std::uint32_t j) {
      const float h = heights_.height[g.index(i, j)];
      if (std::isfinite(h)) known.push_back(h);
      return true;
    });
    if (known.empty()) continue;
    std::nth_element(known.begin(), known.begin() + known.size() / 2, known.end());
    step[f] = known[known.size() / 2] - soles_.z[f];
  }
  return step;
}

CellBox PlannerView::sole_cells(const Soles& soles) const {
  CellBox box;
  for_each_sole_cell(robot_, options_, soles, occupancy_.grid,
                     [&](std::uint32_t i, std::uint32_t j, double) { box.add(i, j); });
  return box;
}

}  // namespace stepmap::loop
