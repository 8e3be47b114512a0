#include "stepmap/core/blobs.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace stepmap {

namespace {

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

std::vector<std::uint32_t> label_components(std::span<const std::uint32_t> mask,
                                            std::uint32_t width, std::uint32_t height,
                                            std::uint32_t& count) {
  // Two passes with union-find over provisional labels, then a renumbering in raster order of
  // first cells: provisional labels are handed out in raster order, and a component's smallest
  // provisional label is its first cell's, so ordering roots by their smallest label is raster
  // order.
  std::vector<std::uint32_t> labels(mask.size(), 0);
  std::vector<std::uint32_t> parent{0};
  for (std::uint32_t y = 0; y < height; ++y) {
    for (std::uint32_t x = 0; x < width; ++x) {
      const std::size_t i = std::size_t{y} * width + x;
      if (mask[i] == 0) continue;
      std::uint32_t best = 0;
      std::uint32_t neighbours[4];
      int n = 0;
      if (x > 0 && labels[i - 1]) neighbours[n++] = labels[i - 1];
      if (y > 0) {
        const std::size_t up = i - width;
        if (x > 0 && labels[up - 1]) neighbours[n++] = labels[up - 1];
        if (labels[up]) neighbours[n++] = labels[up];
        if (x + 1 < width && labels[up + 1]) neighbours[n++] = labels[up + 1];
      }
      for (int k = 0; k < n; ++k) {
        const std::uint32_t r = find(parent, neighbours[k]);
        best = best == 0 ? r : std::min(best, r);
      }
      if (best == 0) {
        best = static_cast<std::uint32_t>(parent.size());
        parent.push_back(best);
      } else {
        for (int k = 0; k < n; ++k) {
          const std::uint32_t r = find(parent, neighbours[k]);
          parent[r] = best;  // roots always point to the smaller label
        }
      }
      labels[i] = best;
    }
  }
  std::vector<std::uint32_t> final_label(parent.size(), 0);
  count = 0;
  for (std::uint32_t p = 1; p < parent.size(); ++p) {
    const std::uint32_t r = find(parent, p);
    if (r == p) final_label[p] = ++count;
  }
  for (auto& l : labels) {
    if (l) l = final_label[find(parent, l)];
  }
  return labels;
}

namespace {

// Per-component sums of the cell centres (relative to the grid origin, for precision on large
// grids), the bounding box and the colour classes' counts.
struct Sums {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  std::uint32_t i0 = 0xFFFFFFFFu, j0 = 0xFFFFFFFFu, i1 = 0, j1 = 0;
  std::map<std::uint32_t, std::size_t> classes;
};

// The blobs from their sums. `cells_of(l, points)` appends the cells of component l (for the
// minimum-area rectangle of a near-square blob).
template <typename CellsOf>
std::vector<Blob> finish_blobs(const std::vector<Sums>& sums, const GridSpec& grid,
                               CellsOf&& cells_of) {
  std::vector<Blob> blobs;
  const double cell_variance = grid.resolution * grid.resolution / 12.0;
  for (std::uint32_t l = 1; l < sums.size(); ++l) {
    const Sums& s = sums[l];
    if (s.n == 0) continue;
    Blob b;
    b.label = l;
    b.cells = static_cast<std::size_t>(s.n);
    b.area = s.n * grid.resolution * grid.resolution;
    const double mx = s.sx / s.n, my = s.sy / s.n;
    b.cx = grid.x0 + mx;
    b.cy = grid.y0 + my;
    Eigen::Matrix2d cov;
    cov << s.sxx / s.n - mx * mx, s.sxy / s.n - mx * my, s.sxy / s.n - mx * my,
        s.syy / s.n - my * my;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const double major = std::max(eig.eigenvalues()(1), 0.0);
    const double minor = std::max(eig.eigenvalues()(0), 0.0);
    b.major_axis = std::sqrt(12.0 * (major + cell_variance));
    b.minor_axis = std::sqrt(12.0 * (minor + cell_variance));
    const Eigen::Vector2d axis = eig.eigenvectors().col(1);
    b.orientation = std::atan2(axis.y(), axis.x());
    if (major < 1.2 * minor && s.n >= 4) {
      // Near-square: the moments are nearly isotropic and their axes say nothing; the minimum-
      // area rectangle around the cells gives the sides' heading (modulo 90 degrees).
      std::vector<cv::Point2f> points;
      cells_of(l, points);
      const cv::RotatedRect r = cv::minAreaRect(points);
      double angle = r.angle * std::numbers::pi / 180.0;
      if (r.size.width < r.size.height) angle += std::numbers::pi / 2;
      b.orientation = angle;
    }
    if (b.orientation <= -std::numbers::pi / 2) b.orientation += std::numbers::pi;
    if (b.orientation > std::numbers::pi / 2) b.orientation -= std::numbers::pi;
    b.i0 = s.i0;
    b.i1 = s.i1;
    b.j0 = s.j0;
    b.j1 = s.j1;
    std::size_t best = 0;
    for (const auto& [k, n] : s.classes) {
      if (n > best) {
        best = n;
        b.colour_class = static_cast<int>(k);
      }
    }
    blobs.push_back(b);
  }
  return blobs;
}

// The first cell at or after `from` in a packed row whose bit is `set`, or `width` if none.
std::uint32_t next_cell(const std::uint32_t* row, std::uint32_t width, std::uint32_t from,
                        bool set) {
  const std::uint32_t words = (width + 31) / 32;
  std::uint32_t w = from / 32;
  if (w >= words) return width;
  const std::uint32_t flip = set ? 0u : 0xFFFFFFFFu;
  std::uint32_t bits = (row[w] ^ flip) & (0xFFFFFFFFu << (from % 32));
  while (bits == 0) {
    if (++w == words) return width;
    bits = row[w] ^ flip;
  }
  return std::min(width, 32 * w + static_cast<std::uint32_t>(std::countr_zero(bits)));
}

}  // namespace

std::vector<Blob> blob_moments(std::span<const std::uint32_t> labels, std::uint32_t count,
                               const GridSpec& grid, std::span<const std::uint32_t> segment) {
  std::vector<Sums> sums(count + 1);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const std::size_t c = grid.index(i, j);
      const std::uint32_t l = labels[c];
      if (l == 0 || l > count) continue;
      Sums& s = sums[l];
      const double x = (i + 0.5) * grid.resolution, y = (j + 0.5) * grid.resolution;
      s.n += 1;
      s.sx += x;
      s.sy += y;
      s.sxx += x * x;
      s.sxy += x * y;
      s.syy += y * y;
      s.i0 = std::min(s.i0, i);
      s.i1 = std::max(s.i1, i);
      s.j0 = std::min(s.j0, j);
      s.j1 = std::max(s.j1, j);
      if (!segment.empty() && segment[c] >= 2) ++s.classes[segment[c] - 2];
    }
  }
  return finish_blobs(sums, grid, [&](std::uint32_t l, std::vector<cv::Point2f>& points) {
    const Sums& s = sums[l];
    for (std::uint32_t j = s.j0; j <= s.j1; ++j) {
      for (std::uint32_t i = s.i0; i <= s.i1; ++i) {
        if (labels[grid.index(i, j)] == l) {
          points.emplace_back(static_cast<float>(i), static_cast<float>(j));
        }
      }
    }
  });
}

std::vector<MaskRun> label_packed_runs(std::span<const std::uint32_t> words, std::uint32_t width,
                                       std::uint32_t height, std::uint32_t& count) {
  // Union-find over the runs, which are numbered in raster order of their first cells; a
  // component's first run holds its first cell, so numbering the roots by their smallest run
  // gives label_components' raster order.
  count = 0;
  const std::uint32_t per_row = (width + 31) / 32;
  std::vector<MaskRun> runs;
  if (width == 0 || words.size() < std::size_t{per_row} * height) return runs;
  std::vector<std::uint32_t> parent;
  std::size_t prev_begin = 0, prev_end = 0;  // the previous row's runs
  for (std::uint32_t y = 0; y < height; ++y) {
    const std::uint32_t* row = words.data() + std::size_t{y} * per_row;
    const std::size_t row_begin = runs.size();
    std::size_t above = prev_begin;
    for (std::uint32_t x = next_cell(row, width, 0, true); x < width;
         x = next_cell(row, width, x, true)) {
      const std::uint32_t end = next_cell(row, width, x, false);
      const auto id = static_cast<std::uint32_t>(runs.size());
      runs.push_back({y, x, end, id});
      parent.push_back(id);
      // 8-connectivity: a run above touches [x - 1, end + 1). Runs above that end left of it
      // touch no later run of this row either.
      while (above < prev_end && runs[above].x1 < x) ++above;
      for (std::size_t a = above; a < prev_end && runs[a].x0 <= end; ++a) {
        std::uint32_t ra = find(parent, static_cast<std::uint32_t>(a));
        std::uint32_t rb = find(parent, id);
        if (ra == rb) continue;
        if (ra > rb) std::swap(ra, rb);
        parent[rb] = ra;  // roots always point to the smaller run
      }
      x = end;
    }
    prev_begin = row_begin;
    prev_end = runs.size();
  }
  std::vector<std::uint32_t> final_label(runs.size(), 0);
  for (std::uint32_t r = 0; r < runs.size(); ++r) {
    const std::uint32_t root = find(parent, r);
    final_label[r] = root == r ? ++count : final_label[root];  // a root precedes its runs
  }
  for (std::uint32_t r = 0; r < runs.size(); ++r) runs[r].label = final_label[r];
  return runs;
}

std::vector<std::uint32_t> labels_from_runs(std::span<const MaskRun> runs, std::uint32_t width,
                                            std::uint32_t height) {
  std::vector<std::uint32_t> labels(std::size_t{width} * height, 0);
  for (const MaskRun& r : runs) {
    if (r.y >= height || r.x1 > width || r.x0 >= r.x1) continue;
    std::fill(labels.begin() + static_cast<std::ptrdiff_t>(std::size_t{r.y} * width + r.x0),
              labels.begin() + static_cast<std::ptrdiff_t>(std::size_t{r.y} * width + r.x1),
              r.label);
  }
  return labels;
}

std::vector<Blob> blob_moments(std::span<const MaskRun> runs, std::uint32_t count,
                               const GridSpec& grid, std::span<const std::uint32_t> segment) {
  std::vector<Sums> sums(count + 1);
  // Sums of i and i^2 over the cells [0, n): the run's sums in closed form, so the cost is per
  // run, not per cell.
  auto s1 = [](double n) {
    return n * (n - 1) / 2;
  };
  auto s2 = [](double n) {
    return (n - 1) * n * (2 * n - 1) / 6;
  };
  const double res = grid.resolution;
  for (const MaskRun& r : runs) {
    if (r.label == 0 || r.label > count || r.x0 >= r.x1 || r.x1 > grid.width ||
        r.y >= grid.height) {
      continue;
    }
    Sums& s = sums[r.label];
    const double n = r.x1 - r.x0;
    // Sum over the run of (i + 0.5) and of (i + 0.5)^2.
    const double si = s1(r.x1) - s1(r.x0) + 0.5 * n;
    const double sii = (s2(r.x1) - s2(r.x0)) + (s1(r.x1) - s1(r.x0)) + 0.25 * n;
    const double y = (r.y + 0.5) * res;
    s.n += n;
    s.sx += res * si;
    s.sy += n * y;
    s.sxx += res * res * sii;
    s.sxy += y * res * si;
    s.syy += n * y * y;
    s.i0 = std::min(s.i0, r.x0);
    s.i1 = std::max(s.i1, r.x1 - 1);
    s.j0 = std::min(s.j0, r.y);
    s.j1 = std::max(s.j1, r.y);
    if (!segment.empty()) {
      for (std::uint32_t i = r.x0; i < r.x1; ++i) {
        const std::uint32_t v = segment[grid.index(i, r.y)];
        if (v >= 2) ++s.classes[v - 2];
      }
    }
  }
  return finish_blobs(sums, grid, [&](std::uint32_t l, std::vector<cv::Point2f>& points) {
    for (const MaskRun& r : runs) {
      if (r.label != l) continue;
      for (std::uint32_t i = r.x0; i < r.x1; ++i) {
        points.emplace_back(static_cast<float>(i), static_cast<float>(r.y));
      }
    }
  });
}

}  // namespace stepmap
