#include "core/blobs.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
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

std::vector<Blob> blob_moments(std::span<const std::uint32_t> labels, std::uint32_t count,
                               const GridSpec& grid, std::span<const std::uint32_t> segment) {
  struct Sums {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    std::uint32_t i0 = 0xFFFFFFFFu, j0 = 0xFFFFFFFFu, i1 = 0, j1 = 0;
    std::map<std::uint32_t, std::size_t> classes;
  };
  std::vector<Sums> sums(count + 1);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const std::size_t c = grid.index(i, j);
      const std::uint32_t l = labels[c];
      if (l == 0 || l > count) continue;
      Sums& s = sums[l];
      // Relative to the grid origin, for precision on large grids.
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
  std::vector<Blob> blobs;
  const double cell_variance = grid.resolution * grid.resolution / 12.0;
  for (std::uint32_t l = 1; l <= count; ++l) {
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
      for (std::uint32_t j = s.j0; j <= s.j1; ++j) {
        for (std::uint32_t i = s.i0; i <= s.i1; ++i) {
          if (labels[grid.index(i, j)] == l) {
            points.emplace_back(static_cast<float>(i), static_cast<float>(j));
          }
        }
      }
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

}  // namespace stepmap
