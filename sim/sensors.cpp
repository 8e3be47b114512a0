#include "stepmap/sim/sensors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>

namespace stepmap::sim {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t hash3(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return mix(mix(mix(seed + 0x9E3779B97F4A7C15ull) ^ stream) + index * 0x9E3779B97F4A7C15ull);
}

// Traces sub-pixel rows [row0, row1) of a camera (rays.camera.width * supersample rays each)
// as 4x4 tiles from T_world_cam. Ray directions are R (x, y, 1), so tfar is Z-depth; rays and
// hits come back in raster order of the sub-pixels.
void trace_rows(const TracedScene& scene, const CameraRays& rays, const Pose& T_world_cam,
                std::size_t row0, std::size_t row1, std::vector<Ray>& out, std::vector<Hit>& hits) {
  const std::size_t width =
      std::size_t{rays.camera.width} * static_cast<std::size_t>(rays.supersample);
  const Eigen::Matrix3f R = T_world_cam.linear().cast<float>();
  const Eigen::Vector3f o = T_world_cam.translation().cast<float>();
  out.resize((row1 - row0) * width);
  for (std::size_t i = row0 * width; i < row1 * width; ++i) {
    const Eigen::Vector2f& n = rays.normal[i];
    out[i - row0 * width] = {o, R * Eigen::Vector3f(n.x(), n.y(), 1.0f), 1e30f};
  }
  hits.resize(out.size());
  scene.trace_image(out, hits, width);
}

// Standard normals from a SplitMix64 stream, both Box-Muller outputs used.
class RowNoise {
 public:
  explicit RowNoise(std::uint64_t seed) : state_(seed) {}
  void three(double out[3]) {
    for (int i = 0; i < 3; ++i) out[i] = next();
  }

 private:
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(bits() >> 11) + 1.0) * (1.0 / 9007199254740993.0);
    const double u2 = static_cast<double>(bits() >> 11) * (1.0 / 9007199254740992.0);
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(6.283185307179586 * u2);
    has_spare_ = true;
    return r * std::cos(6.283185307179586 * u2);
  }
  std::uint64_t bits() { return mix(state_ += 0x9E3779B97F4A7C15ull); }
  std::uint64_t state_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace

double hashed_uniform(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return static_cast<double>(hash3(seed, stream, index) >> 11) * (1.0 / 9007199254740992.0);
}

double hashed_gaussian(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  const double u1 = (static_cast<double>(hash3(seed, stream, 2 * index) >> 11) + 1.0) *
                    (1.0 / 9007199254740993.0);
  const double u2 = hashed_uniform(seed, stream, 2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

CameraRays make_camera_rays(const CameraModel& camera, int supersample) {
  CameraRays rays;
  rays.camera = camera;
  rays.supersample = std::max(1, supersample);
  const int n = rays.supersample;
  const std::size_t w = std::size_t{camera.width} * static_cast<std::size_t>(n);
  const std::size_t h = std::size_t{camera.height} * static_cast<std::size_t>(n);
  rays.normal.resize(w * h);
  parallel_for(h, 8, [&](std::size_t begin, std::size_t end) {
    for (std::size_t row = begin; row < end; ++row) {
      for (std::size_t col = 0; col < w; ++col) {
        const double u = (static_cast<double>(col) + 0.5) / n - 0.5;
        const double v = (static_cast<double>(row) + 0.5) / n - 0.5;
        double x = 0, y = 0;
        undistort_normalized(camera.distortion, (u - camera.cx) / camera.fx,
                             (v - camera.cy) / camera.fy, x, y);
        rays.normal[row * w + col] = Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y));
      }
    }
  });
  return rays;
}

ImageRGB8 render_colour(const TracedScene& scene, const CameraRays& rays, const Pose& T_world_cam,
                        const ColourOptions& options) {
  const CameraModel& c = rays.camera;
  const int n = rays.supersample;
  const std::size_t row_rays = std::size_t{c.width} * static_cast<std::size_t>(n);
  ImageRGB8 image(c.width, c.height);
  const Eigen::Vector3f to_light = -scene.scene().light.direction.cast<float>();
  const float ambient = static_cast<float>(scene.scene().light.ambient);
  parallel_for(c.height, 4, [&](std::size_t v0, std::size_t v1) {
    std::vector<Ray> ray_buffer;
    std::vector<Hit> hits;
    // The band's sub-pixel rows at once.
    const std::size_t sub_rows = static_cast<std::size_t>(n) * row_rays;
    trace_rows(scene, rays, T_world_cam, v0 * static_cast<std::size_t>(n),
               v1 * static_cast<std::size_t>(n), ray_buffer, hits);
    for (std::size_t v = v0; v < v1; ++v) {
      const std::size_t band_offset = (v - v0) * sub_rows;
      // One noise stream per image row, seeded by (seed, frame, row): the same image whichever
      // thread renders the row.
      RowNoise row_noise(hash3(options.seed, options.frame, v));
      for (std::uint32_t u = 0; u < c.width; ++u) {
        float acc[3] = {0, 0, 0};
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            const std::size_t k = band_offset + static_cast<std::size_t>(sy) * row_rays +
                                  std::size_t{u} * static_cast<std::size_t>(n) +
                                  static_cast<std::size_t>(sx);
            const Hit& h = hits[k];
            if (h.object == kMissId) continue;  // black beyond the world
            const Eigen::Vector3f p = ray_buffer[k].origin + h.t * ray_buffer[k].direction;
            const Colour col = scene.colour_at(h, p);
            const float shade = ambient + (1.0f - ambient) * std::max(0.0f, h.normal.dot(to_light));
            for (int ch = 0; ch < 3; ++ch) acc[ch] += col[static_cast<std::size_t>(ch)] * shade;
          }
        }
        std::uint8_t* px = image.at(u, static_cast<std::uint32_t>(v));
        double noise[3] = {0, 0, 0};
        if (options.noise_sigma > 0) row_noise.three(noise);
        for (int ch = 0; ch < 3; ++ch) {
          const double value =
              acc[ch] / static_cast<float>(n * n) + options.noise_sigma * noise[ch];
          px[ch] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
        }
      }
    }
  });
  return image;
}

DepthImage render_z_depth(const TracedScene& scene, const CameraRays& rays, const Pose& T_world_cam,
                          const DepthOptions& options) {
  const CameraModel& c = rays.camera;
  DepthImage z(c.width, c.height);
  // First the exact Z of every pixel, then quantization and edge holes (which look at neighbours).
  parallel_for(c.height, 8, [&](std::size_t v0, std::size_t v1) {
    std::vector<Ray> ray_buffer;
    std::vector<Hit> hits;
    const std::size_t w = c.width;
    trace_rows(scene, rays, T_world_cam, v0, v1, ray_buffer, hits);
    for (std::size_t i = 0; i < hits.size(); ++i) {
      z.metres[v0 * w + i] = hits[i].object == kMissId ? kNaN : hits[i].t;
    }
  });
  DepthImage out(c.width, c.height);
  parallel_for(c.height, 8, [&](std::size_t v0, std::size_t v1) {
    for (std::size_t v = v0; v < v1; ++v) {
      for (std::uint32_t u = 0; u < c.width; ++u) {
        const std::size_t i = v * c.width + u;
        const float d = z.metres[i];
        float result = kNaN;
        if (std::isfinite(d) && d >= options.min_range && d <= options.max_range) {
          bool edge = false;
          for (auto [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
            const long uu = static_cast<long>(u) + du, vv = static_cast<long>(v) + dv;
            if (uu < 0 || vv < 0 || uu >= static_cast<long>(c.width) ||
                vv >= static_cast<long>(c.height))
              continue;
            const float e =
                z.metres[static_cast<std::size_t>(vv) * c.width + static_cast<std::size_t>(uu)];
            if (!std::isfinite(e) || std::abs(e - d) > options.edge_jump * d) edge = true;
          }
          const bool hole = edge && hashed_uniform(options.seed, options.frame, i) <
                                        options.edge_hole_probability;
          if (!hole)
            result = static_cast<float>(std::round(d * options.counts_per_metre) /
                                        options.counts_per_metre);
        }
        out.metres[i] = result;
      }
    }
  });
  return out;
}

CameraModel overhead_camera_model() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 525;
  c.cx = 319.5;
  c.cy = 239.5;
  c.distortion.k1 = 0.02;
  return c;
}

Pose overhead_depth_pose(const Pose& T_world_colour) {
  Pose T = T_world_colour;
  T.translation() += T.linear() * Eigen::Vector3d(0.025, 0, 0);
  return T;
}

CameraModel head_camera_model() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = 520;
  c.fy = 518;
  c.cx = 321.4;
  c.cy = 242.7;
  c.distortion.k1 = -0.28;
  c.distortion.k2 = 0.09;
  c.distortion.p1 = 0.0006;
  c.distortion.p2 = -0.0004;
  return c;
}

CameraModel depth_camera_model(bool hd) {
  CameraModel c;
  c.width = hd ? 1280 : 640;
  c.height = hd ? 720 : 480;
  c.fx = c.fy = hd ? 670 : 575;
  c.cx = (c.width - 1) / 2.0;
  c.cy = (c.height - 1) / 2.0;
  return c;
}

Pose overhead_camera_pose(const OverheadCamera& camera) {
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(camera.yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(camera.x, camera.y, camera.height);
  return T;
}

CameraModel swissranger_sr2() {
  CameraModel c;
  c.width = 160;
  c.height = 124;
  c.fx = 8.0 / 0.040;  // 8 mm lens, 40 um pixel pitch
  c.fy = 8.0 / 0.054;  // 54 um vertical pitch
  c.cx = 79.5;
  c.cy = 61.5;
  return c;
}

std::vector<float> tof_offset_pattern(const CameraModel& c, const TofOptions& o) {
  // A smooth component (the demodulation's spatial non-uniformity) plus a per-pixel part, scaled
  // to stay within +-offset_amplitude.
  std::vector<float> offsets(std::size_t{c.width} * c.height);
  const double p1 = 6.283185307 * hashed_uniform(o.pattern_seed, 99, 0),
               p2 = 6.283185307 * hashed_uniform(o.pattern_seed, 99, 1);
  for (std::uint32_t v = 0; v < c.height; ++v) {
    for (std::uint32_t u = 0; u < c.width; ++u) {
      const std::size_t i = std::size_t{v} * c.width + u;
      const double smooth = std::sin(u / 23.0 + p1) * std::cos(v / 17.0 + p2);
      const double speckle = 2 * hashed_uniform(o.pattern_seed, 100, i) - 1;
      offsets[i] = static_cast<float>(o.offset_amplitude * (0.6 * smooth + 0.4 * speckle));
    }
  }
  return offsets;
}

TofFrame render_tof(const TracedScene& scene, const CameraRays& rays, const Pose& T_world_cam,
                    const TofOptions& o) {
  const CameraModel& c = rays.camera;
  const int n = rays.supersample;  // 2: four sub-rays per pixel
  const std::size_t row_rays = std::size_t{c.width} * static_cast<std::size_t>(n);
  TofFrame f;
  f.range = DepthImage(c.width, c.height);
  f.true_range = DepthImage(c.width, c.height);
  f.amplitude.assign(std::size_t{c.width} * c.height, 0);
  f.mixed.assign(std::size_t{c.width} * c.height, 0);
  f.offsets = tof_offset_pattern(c, o);
  parallel_for(c.height, 4, [&](std::size_t v0, std::size_t v1) {
    std::vector<Ray> ray_buffer;
    std::vector<Hit> hits;
    // The band's sub-pixel rows at once.
    const std::size_t sub_rows = static_cast<std::size_t>(n) * row_rays;
    trace_rows(scene, rays, T_world_cam, v0 * static_cast<std::size_t>(n),
               v1 * static_cast<std::size_t>(n), ray_buffer, hits);
    for (std::size_t v = v0; v < v1; ++v) {
      const std::size_t band_offset = (v - v0) * sub_rows;
      for (std::uint32_t u = 0; u < c.width; ++u) {
        const std::size_t i = v * c.width + u;
        double weight_sum = 0, weighted_range = 0, nearest = 1e30, farthest = 0, amplitude = 0;
        int seen = 0;
        bool two_surfaces = false;  // sub-rays on different objects or differently facing faces
        const Hit* first_hit = nullptr;
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            const std::size_t k = band_offset + static_cast<std::size_t>(sy) * row_rays +
                                  std::size_t{u} * static_cast<std::size_t>(n) +
                                  static_cast<std::size_t>(sx);
            const Hit& h = hits[k];
            if (h.object == kMissId) continue;
            const double ray_norm = ray_buffer[k].direction.norm();
            const double r = h.t * ray_norm;  // radial distance
            const double cos_incidence = std::max(
                0.05, static_cast<double>(-h.normal.dot(ray_buffer[k].direction)) / ray_norm);
            const double a = o.amplitude_at_1m * scene.reflectivity_at(h) * cos_incidence / (r * r);
            weight_sum += a;
            weighted_range += a * r;
            amplitude += a;
            nearest = std::min(nearest, r);
            farthest = std::max(farthest, r);
            ++seen;
            if (!first_hit) {
              first_hit = &h;
            } else if (h.object != first_hit->object || h.normal.dot(first_hit->normal) < 0.9f) {
              two_surfaces = true;
            }
          }
        }
        if (seen == 0) {
          f.range.metres[i] = f.true_range.metres[i] = kNaN;
          continue;
        }
        // A pixel straddling a depth edge integrates both surfaces: the phase, hence the range,
        // is the amplitude-weighted blend (a "flying" pixel between foreground and background).
        // (A surface seen at a grazing angle also spreads its sub-ray ranges, but its blend is
        // the true mean range over the pixel, not a point between two surfaces.)
        const bool mixed = two_surfaces && farthest - nearest > o.mixed_threshold;
        f.mixed[i] = mixed ? 1 : 0;
        const double blended = weighted_range / weight_sum;
        f.true_range.metres[i] = static_cast<float>(mixed ? nearest : blended);
        const double mean_amplitude = amplitude / (n * n);
        f.amplitude[i] =
            static_cast<std::uint16_t>(std::clamp(std::lround(mean_amplitude), 0L, 65535L));
        if (mean_amplitude < o.min_amplitude) {
          f.range.metres[i] = kNaN;
          continue;
        }
        double measured = blended + f.offsets[i] +
                          o.noise_per_metre * blended * hashed_gaussian(o.seed, o.frame, i);
        measured = std::fmod(measured, o.wrap_range);
        if (measured < 0) measured += o.wrap_range;
        f.range.metres[i] = static_cast<float>(measured);
      }
    }
  });
  return f;
}

namespace {

// Cells of `grid` in which some ray of a frame first hits a surface that `counts(hit, point,
// cell)` accepts. Bands share cells, so each collects its own and merges under a lock (setting a
// flag is order-independent: the result does not depend on the thread count).
template <class Counts>
std::vector<std::uint8_t> cells_hit(const TracedScene& scene, const CameraRays& rays,
                                    const Pose& T_world_cam, const GridSpec& grid,
                                    Counts&& counts) {
  std::vector<std::uint8_t> seen(grid.cell_count(), 0);
  const std::size_t w = std::size_t{rays.camera.width} * static_cast<std::size_t>(rays.supersample);
  const std::size_t rows = rays.normal.size() / w;
  std::mutex merge;
  parallel_for(rows, 16, [&](std::size_t r0, std::size_t r1) {
    std::vector<Ray> ray_buffer;
    std::vector<Hit> hits;
    trace_rows(scene, rays, T_world_cam, r0, r1, ray_buffer, hits);
    std::vector<std::uint32_t> cells;
    for (std::size_t k = 0; k < hits.size(); ++k) {
      if (hits[k].object == kMissId) continue;
      const Eigen::Vector3f offset = hits[k].t * ray_buffer[k].direction;
      const Eigen::Vector3f p = ray_buffer[k].origin + offset;
      const double i = std::floor((p.x() - grid.x0) / grid.resolution);
      const double j = std::floor((p.y() - grid.y0) / grid.resolution);
      if (i < 0 || j < 0 || i >= grid.width || j >= grid.height) continue;
      const std::size_t cell =
          grid.index(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
      if (counts(hits[k], offset.norm(), p, cell))
        cells.push_back(static_cast<std::uint32_t>(cell));
    }
    const std::lock_guard<std::mutex> lock(merge);
    for (std::uint32_t c : cells) seen[c] = 1;
  });
  return seen;
}

}  // namespace

std::vector<std::uint8_t> seen_floor_cells(const TracedScene& scene, const CameraRays& rays,
                                           const Pose& T_world_cam, const GridSpec& grid) {
  // The floor, or a flat patch lying on it (the camera saw that floor cell's colour).
  return cells_hit(scene, rays, T_world_cam, grid,
                   [&](const Hit& hit, float, const Eigen::Vector3f&, std::size_t) {
                     return hit.object == kFloorId ||
                            (hit.object >= 0 &&
                             scene.scene().objects[static_cast<std::size_t>(hit.object)].planar());
                   });
}

namespace {

// Vertical rays over a grid, supersample^2 per cell; calls cell(i, j, hits of that cell).
template <class Cell>
void vertical_rays(const TracedScene& scene, const GridSpec& grid, int supersample, Cell&& cell) {
  const int s = std::max(1, supersample);
  const float top = 50.0f;
  parallel_for(grid.height, 4, [&](std::size_t j0, std::size_t j1) {
    std::vector<Ray> rays(static_cast<std::size_t>(s * s));
    std::vector<Hit> hits(rays.size());
    for (std::size_t j = j0; j < j1; ++j) {
      for (std::uint32_t i = 0; i < grid.width; ++i) {
        for (int sy = 0; sy < s; ++sy) {
          for (int sx = 0; sx < s; ++sx) {
            const double x = grid.x0 + (i + (sx + 0.5) / s) * grid.resolution;
            const double y = grid.y0 + (static_cast<double>(j) + (sy + 0.5) / s) * grid.resolution;
            rays[static_cast<std::size_t>(sy * s + sx)] = {
                Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), top),
                Eigen::Vector3f(0, 0, -1), 1e30f};
          }
        }
        scene.trace(rays, hits);
        cell(i, static_cast<std::uint32_t>(j), hits, top);
      }
    }
  });
}

}  // namespace

std::vector<std::uint8_t> seen_top_cells(const TracedScene& scene, const CameraRays& rays,
                                         const Pose& T_world_cam, const HeightMap& top,
                                         double max_range, double tolerance) {
  return cells_hit(scene, rays, T_world_cam, top.grid,
                   [&](const Hit& hit, float range, const Eigen::Vector3f& p, std::size_t cell) {
                     if (hit.object == kRobotId || hit.object == kRobotMarkerId) return false;
                     return range <= max_range && p.z() >= top.height[cell] - tolerance;
                   });
}

namespace {

// Per pixel, whether any (any_ray) or every one of its rays first hits an object `hit` accepts.
template <typename Accept>
std::vector<std::uint8_t> pixels_hitting(const TracedScene& scene, const CameraRays& rays,
                                         const Pose& T_world_cam, bool any_ray, Accept hit) {
  const std::size_t ss = static_cast<std::size_t>(rays.supersample);
  const std::size_t width = rays.camera.width, w = width * ss;
  std::vector<std::uint8_t> mask(width * rays.camera.height, any_ray ? 0 : 1);
  parallel_for(rays.camera.height, 8, [&](std::size_t y0, std::size_t y1) {
    std::vector<Ray> ray_buffer;
    std::vector<Hit> hits;
    trace_rows(scene, rays, T_world_cam, y0 * ss, y1 * ss, ray_buffer, hits);
    for (std::size_t k = 0; k < hits.size(); ++k) {
      const std::size_t row = y0 * ss + k / w, col = k % w;
      const bool accepted = hit(hits[k].object);
      if (accepted == any_ray) mask[(row / ss) * width + col / ss] = any_ray ? 1 : 0;
    }
  });
  return mask;
}

}  // namespace

std::vector<std::uint8_t> object_pixels(const TracedScene& scene, const CameraRays& rays,
                                        const Pose& T_world_cam, int object) {
  return pixels_hitting(scene, rays, T_world_cam, false, [&](int id) { return id == object; });
}

std::vector<std::uint8_t> robot_pixels(const TracedScene& scene, const CameraRays& rays,
                                       const Pose& T_world_cam) {
  return pixels_hitting(scene, rays, T_world_cam, true,
                        [](int id) { return id == kRobotId || id == kRobotMarkerId; });
}

HeightMap truth_height_map(const TracedScene& scene, const GridSpec& grid, int supersample) {
  HeightMap map = HeightMap::filled(grid, 0.0f);
  vertical_rays(scene, grid, supersample,
                [&](std::uint32_t i, std::uint32_t j, const std::vector<Hit>& hits, float top) {
                  float best = 0.0f;
                  for (const Hit& h : hits) {
                    if (h.object >= 0) best = std::max(best, top - h.t);
                  }
                  map.at(i, j) = best;
                });
  return map;
}

FloorTruth truth_floor(const TracedScene& scene, const GridSpec& grid, int supersample) {
  FloorTruth truth{grid, std::vector<std::uint8_t>(grid.cell_count()),
                   std::vector<std::uint8_t>(grid.cell_count())};
  vertical_rays(scene, grid, supersample,
                [&](std::uint32_t i, std::uint32_t j, const std::vector<Hit>& hits, float) {
                  std::size_t patch_rays = 0;
                  for (const Hit& h : hits) {
                    if (h.object < 0) continue;
                    const bool planar =
                        scene.scene().objects[static_cast<std::size_t>(h.object)].planar();
                    if (planar) {
                      ++patch_rays;
                    } else {
                      truth.solid[grid.index(i, j)] = 1;
                    }
                  }
                  if (2 * patch_rays > hits.size()) truth.patch[grid.index(i, j)] = 1;
                });
  return truth;
}

}  // namespace stepmap::sim
