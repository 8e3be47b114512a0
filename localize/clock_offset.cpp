#include "stepmap/localize/clock_offset.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <thread>

namespace stepmap::localize {

namespace {

// A camera pose ready to project floor points: p_cam = R_cam_world * (X, Y, 0) + t_cam_world.
struct Projector {
  Eigen::Matrix3d R_cam_world;
  Eigen::Vector3d t_cam_world;
};

Projector projector_of(const Pose& T_world_cam) {
  const Pose T_cam_world = T_world_cam.inverse();
  return {T_cam_world.linear(), T_cam_world.translation()};
}

// Projects (X, Y, 0) into the distorted image; false when behind the camera, beyond the
// distortion's fold or outside [border, W-1-border] x [border, H-1-border].
bool project(const CameraModel& camera, double fold_r2, const Projector& P, double X, double Y,
             double border, double& u, double& v) {
  const Eigen::Vector3d p = P.R_cam_world.col(0) * X + P.R_cam_world.col(1) * Y + P.t_cam_world;
  if (!(p.z() > 1e-6)) return false;
  const double x = p.x() / p.z(), y = p.y() / p.z();
  if (!(x * x + y * y < fold_r2)) return false;
  double xd = 0, yd = 0;
  distort_normalized(camera.distortion, x, y, xd, yd);
  u = camera.fx * xd + camera.cx;
  v = camera.fy * yd + camera.cy;
  return u >= border && v >= border && u <= camera.width - 1.0 - border &&
         v <= camera.height - 1.0 - border;
}

// Bilinear RGB at (u, v), pixel centres at integer coordinates; (u, v) inside the image.
void sample_rgb(const ImageRGB8View& image, double u, double v, float out[3]) {
  const auto x0 = std::min(static_cast<std::uint32_t>(u), image.width - 2);
  const auto y0 = std::min(static_cast<std::uint32_t>(v), image.height - 2);
  const float fx = static_cast<float>(u - x0), fy = static_cast<float>(v - y0);
  const std::uint8_t* p00 = &image.pixels[(std::size_t{y0} * image.width + x0) * 3];
  const std::uint8_t* p10 = p00 + 3;
  const std::uint8_t* p01 = p00 + std::size_t{image.width} * 3;
  const std::uint8_t* p11 = p01 + 3;
  for (int c = 0; c < 3; ++c) {
    const float top = p00[c] + (p10[c] - p00[c]) * fx;
    const float bottom = p01[c] + (p11[c] - p01[c]) * fx;
    out[c] = top + (bottom - top) * fy;
  }
}

// The floor the camera sees, as an axis-aligned box: a 9 x 9 grid of pixels cast onto z = 0,
// rays clipped at max_range.
void floor_footprint(const CameraModel& camera, const Pose& T_world_cam, double max_range,
                     double box[4]) {
  box[0] = box[1] = std::numeric_limits<double>::infinity();
  box[2] = box[3] = -std::numeric_limits<double>::infinity();
  const Eigen::Vector3d eye = T_world_cam.translation();
  for (int a = 0; a <= 8; ++a) {
    for (int b = 0; b <= 8; ++b) {
      const double u = (camera.width - 1.0) * a / 8, v = (camera.height - 1.0) * b / 8;
      double x = 0, y = 0;
      undistort_normalized(camera.distortion, (u - camera.cx) / camera.fx,
                           (v - camera.cy) / camera.fy, x, y);
      const Eigen::Vector3d d = (T_world_cam.linear() * Eigen::Vector3d(x, y, 1.0)).normalized();
      double s = max_range;
      if (d.z() < -1e-9) s = std::min(s, -eye.z() / d.z());
      const Eigen::Vector3d hit = eye + s * d;
      box[0] = std::min(box[0], hit.x());
      box[1] = std::min(box[1], hit.y());
      box[2] = std::max(box[2], hit.x());
      box[3] = std::max(box[3], hit.y());
    }
  }
}

struct PairCurve {
  std::size_t first_frame = 0;
  std::vector<double> sum;  // per candidate: the kept points' summed squared differences
  std::size_t points = 0, dropped = 0;
};

// One pair's cost over the candidates; `poses[f][k]` is frame f's camera at candidate k.
PairCurve pair_curve(const CameraModel& camera, double fold_r2, const OffsetFrame& fa,
                     const OffsetFrame& fb, std::span<const Pose> poses_a,
                     std::span<const Pose> poses_b, std::size_t centre,
                     const ClockOffsetOptions& o) {
  const std::size_t n = poses_a.size();
  PairCurve curve;
  curve.sum.assign(n, 0.0);
  std::vector<Projector> pa(n), pb(n);
  for (std::size_t k = 0; k < n; ++k) {
    pa[k] = projector_of(poses_a[k]);
    pb[k] = projector_of(poses_b[k]);
  }
  double box[4];
  floor_footprint(camera, poses_a[centre], o.max_range_m, box);
  const Eigen::Vector3d eye_a = poses_a[centre].translation(),
                        eye_b = poses_b[centre].translation();
  const double outlier = 3.0 * o.outlier_rms * o.outlier_rms;
  std::vector<double> residual(n);
  const double step = o.floor_spacing_m;
  for (double Y = std::floor(box[1] / step) * step; Y <= box[3]; Y += step) {
    for (double X = std::floor(box[0] / step) * step; X <= box[2]; X += step) {
      if (std::hypot(X - eye_a.x(), Y - eye_a.y()) > o.max_range_m) continue;
      if (o.off_floor && o.off_floor(X, Y)) continue;
      double u = 0, v = 0;
      if (!project(camera, fold_r2, pa[centre], X, Y, o.border_px, u, v) ||
          !project(camera, fold_r2, pb[centre], X, Y, o.border_px, u, v)) {
        continue;
      }
      if (line_of_sight_blocked(eye_a, X, Y, fa.body, o.body_margin_m) ||
          line_of_sight_blocked(eye_b, X, Y, fb.body, o.body_margin_m)) {
        continue;
      }
      // The same point at every candidate, or it is not sampled at all: the cost of each
      // candidate then sums over the same points.
      bool inside = true;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < n && inside; ++k) {
        double ua = 0, va = 0, ub = 0, vb = 0;
        inside = project(camera, fold_r2, pa[k], X, Y, 0.0, ua, va) &&
                 project(camera, fold_r2, pb[k], X, Y, 0.0, ub, vb);
        if (!inside) break;
        float ca[3], cb[3];
        sample_rgb(fa.image, ua, va, ca);
        sample_rgb(fb.image, ub, vb, cb);
        double r = 0;
        for (int c = 0; c < 3; ++c) r += static_cast<double>(ca[c] - cb[c]) * (ca[c] - cb[c]);
        residual[k] = r;
        best = std::min(best, r);
      }
      if (!inside) continue;
      if (best > outlier) {
        ++curve.dropped;
        continue;
      }
      for (std::size_t k = 0; k < n; ++k) curve.sum[k] += residual[k];
      ++curve.points;
    }
  }
  return curve;
}

// The index of the smallest entry and its parabola-refined position in units of the step.
double refined_minimum(std::span<const double> cost, std::size_t& at) {
  at = static_cast<std::size_t>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  if (at == 0 || at + 1 == cost.size()) return static_cast<double>(at);
  const double l = cost[at - 1], c = cost[at], r = cost[at + 1];
  const double curvature = l - 2 * c + r;
  if (!(curvature > 0)) return static_cast<double>(at);
  return static_cast<double>(at) + 0.5 * (l - r) / curvature;
}

struct Stage {
  std::vector<double> offsets;
  std::vector<PairCurve> pairs;
  std::vector<double> cost;  // mean per kept point
};

Result<Stage> run_stage(const CameraModel& camera, std::span<const OffsetFrame> frames,
                        const CameraPoseAt& T_world_cam_at, std::vector<double> offsets,
                        const ClockOffsetOptions& o) {
  Stage stage;
  stage.offsets = std::move(offsets);
  const std::size_t n = stage.offsets.size(), centre = n / 2;
  std::vector<std::vector<Pose>> poses(frames.size());
  std::vector<bool> usable(frames.size(), true);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    poses[f].reserve(n);
    for (double offset : stage.offsets) {
      auto T = T_world_cam_at(frames[f].stamp + offset);
      if (!T) {
        usable[f] = false;
        break;
      }
      poses[f].push_back(*T);
    }
  }
  struct PairIndex {
    std::size_t a, b;
  };
  std::vector<PairIndex> wanted;
  for (std::size_t a = 0; a < frames.size(); ++a) {
    for (double gap : o.pair_gaps_s) {
      // The frame nearest to stamp + gap, if it lies within half a frame interval of it.
      const double want = frames[a].stamp + gap;
      const auto it = std::lower_bound(frames.begin() + a + 1, frames.end(), want,
                                       [](const OffsetFrame& f, double t) { return f.stamp < t; });
      std::size_t b = static_cast<std::size_t>(it - frames.begin());
      if (b > a + 1 &&
          (b == frames.size() || frames[b].stamp - want > want - frames[b - 1].stamp)) {
        --b;
      }
      if (b >= frames.size() || b == a) continue;
      const double interval = (frames[b].stamp - frames[a].stamp) / static_cast<double>(b - a);
      if (std::abs(frames[b].stamp - want) > 0.5 * interval + 1e-9) continue;
      if (!usable[a] || !usable[b]) continue;
      wanted.push_back({a, b});
    }
  }
  const double fold_r2 = fold_radius_sq(camera.distortion);
  std::vector<PairCurve> curves(wanted.size());
  // Pairs are independent: split across the cores, gathered in pair order (deterministic).
  const std::size_t workers = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8);
  std::vector<std::thread> threads;
  for (std::size_t w = 0; w < workers; ++w) {
    threads.emplace_back([&, w] {
      for (std::size_t p = w; p < wanted.size(); p += workers) {
        const auto [a, b] = wanted[p];
        curves[p] =
            pair_curve(camera, fold_r2, frames[a], frames[b], poses[a], poses[b], centre, o);
        curves[p].first_frame = a;
      }
    });
  }
  for (auto& t : threads) t.join();
  stage.cost.assign(n, 0.0);
  std::size_t points = 0;
  for (PairCurve& c : curves) {
    if (c.points == 0) continue;
    for (std::size_t k = 0; k < n; ++k) stage.cost[k] += c.sum[k];
    points += c.points;
    stage.pairs.push_back(std::move(c));
  }
  if (stage.pairs.empty() || points == 0) {
    return make_error(
        "clock offset: no two frames share a view of the floor at every searched offset (too few "
        "frames for the pair gaps, a mocap track that does not cover them, or the robot's body "
        "hiding the floor)");
  }
  for (double& c : stage.cost) c /= static_cast<double>(points);
  return stage;
}

}  // namespace

Result<ClockOffsetEstimate> estimate_clock_offset(const CameraModel& camera,
                                                  std::span<const OffsetFrame> frames,
                                                  const CameraPoseAt& T_world_cam_at,
                                                  const ClockOffsetOptions& o) {
  STEPMAP_TRY(validate(camera));
  if (!(o.half_range_s > 0) || !(o.coarse_step_s > 0) || !(o.fine_step_s > 0) ||
      !(o.floor_spacing_m > 0) || !(o.max_range_m > 0) || o.pair_gaps_s.empty() ||
      !std::all_of(o.pair_gaps_s.begin(), o.pair_gaps_s.end(),
                   [](double g) { return g > 0 && std::isfinite(g); }) ||
      !std::isfinite(o.centre_s)) {
    return make_error(
        "clock offset: the search needs a finite centre and positive range, steps, "
        "spacing and at least one positive pair gap");
  }
  if (camera.width < 2 || camera.height < 2) return make_error("clock offset: camera too small");
  for (const OffsetFrame& f : frames) {
    if (f.image.width != camera.width || f.image.height != camera.height ||
        f.image.pixels.size() != std::size_t{f.image.width} * f.image.height * 3) {
      return make_error("clock offset: a frame is " + std::to_string(f.image.width) + "x" +
                        std::to_string(f.image.height) + ", the camera " +
                        std::to_string(camera.width) + "x" + std::to_string(camera.height));
    }
    if (!std::isfinite(f.stamp)) return make_error("clock offset: a frame's stamp is not finite");
  }
  if (frames.size() < 2) return make_error("clock offset: needs at least two frames");
  for (std::size_t f = 1; f < frames.size(); ++f) {
    if (!(frames[f].stamp > frames[f - 1].stamp)) {
      return make_error("clock offset: frame stamps must increase (frame " + std::to_string(f) +
                        ")");
    }
  }

  const auto grid = [](double centre, double half, double step) {
    const auto k = static_cast<int>(std::ceil(half / step - 1e-9));
    std::vector<double> offsets;
    for (int i = -k; i <= k; ++i) offsets.push_back(centre + i * step);
    return offsets;
  };
  auto coarse = run_stage(camera, frames, T_world_cam_at,
                          grid(o.centre_s, o.half_range_s, o.coarse_step_s), o);
  if (!coarse) return coarse.error();
  const auto [lo, hi] = std::minmax_element(coarse->cost.begin(), coarse->cost.end());
  if (!(*hi - *lo > 1e-9 * std::max(1.0, *lo))) {
    return make_error(
        "clock offset: the frames agree equally at every offset (the camera did not move)");
  }
  std::size_t at = 0;
  (void)refined_minimum(coarse->cost, at);
  if (at == 0 || at + 1 == coarse->cost.size()) {
    return make_error("clock offset: the disagreement is smallest at the end of the search (" +
                      std::to_string(coarse->offsets[at]) + " s); widen or move the search");
  }
  auto fine = run_stage(camera, frames, T_world_cam_at,
                        grid(coarse->offsets[at], 2 * o.coarse_step_s, o.fine_step_s), o);
  if (!fine) return fine.error();

  ClockOffsetEstimate out;
  out.coarse_offsets = coarse->offsets;
  out.coarse_cost = coarse->cost;
  out.fine_offsets = fine->offsets;
  out.fine_cost = fine->cost;
  out.pairs = fine->pairs.size();
  for (const PairCurve& c : fine->pairs) {
    out.points += c.points;
    out.dropped_points += c.dropped;
  }
  const double step = fine->offsets.size() > 1 ? fine->offsets[1] - fine->offsets[0] : 0.0;
  out.offset_s = fine->offsets.front() + step * refined_minimum(fine->cost, at);

  // Block bootstrap: blocks of consecutive first frames, resampled with replacement.
  std::vector<std::vector<std::size_t>> blocks;
  const auto block_of = [&](std::size_t p) {
    const double since = frames[fine->pairs[p].first_frame].stamp - frames.front().stamp;
    return static_cast<long>(std::floor(since / std::max(o.block_s, 1e-9)));
  };
  for (std::size_t p = 0; p < fine->pairs.size(); ++p) {
    if (blocks.empty() || block_of(blocks.back().front()) != block_of(p)) blocks.emplace_back();
    blocks.back().push_back(p);
  }
  if (blocks.size() >= 2 && o.bootstrap_rounds >= 2) {
    std::mt19937_64 rng(o.seed);
    std::uniform_int_distribution<std::size_t> pick(0, blocks.size() - 1);
    const std::size_t n = fine->offsets.size();
    std::vector<double> cost(n);
    double sum = 0, sum_sq = 0;
    for (std::uint32_t round = 0; round < o.bootstrap_rounds; ++round) {
      std::fill(cost.begin(), cost.end(), 0.0);
      for (std::size_t i = 0; i < blocks.size(); ++i) {
        for (std::size_t p : blocks[pick(rng)]) {
          for (std::size_t k = 0; k < n; ++k) cost[k] += fine->pairs[p].sum[k];
        }
      }
      const double estimate = fine->offsets.front() + step * refined_minimum(cost, at);
      sum += estimate;
      sum_sq += estimate * estimate;
    }
    const double mean = sum / o.bootstrap_rounds;
    out.sigma_s = std::sqrt(
        std::max(0.0, (sum_sq - o.bootstrap_rounds * mean * mean) / (o.bootstrap_rounds - 1.0)));
  } else {
    out.sigma_s = std::numeric_limits<double>::infinity();
  }
  return out;
}

}  // namespace stepmap::localize
