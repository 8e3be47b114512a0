#include "stepmap/sim/calibration_target.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "stepmap/sim/parallel.h"

namespace stepmap::sim {

Checkerboard paper001_board() {
  return {13, 12, 0.05, 1};
}
Checkerboard opencv_sample_board() {
  return {9, 6, 0.025, 1};
}

std::uint8_t checkerboard_value(const Checkerboard& board, double x, double y,
                                const TargetRenderOptions& options) {
  const double s = board.square_m;
  // Squares span [-s, inner_cols * s] x [-s, inner_rows * s]; the margin lies beyond them.
  const double margin = board.margin_squares * s;
  if (x < -s - margin || y < -s - margin || x > board.inner_cols * s + margin ||
      y > board.inner_rows * s + margin) {
    return options.background;
  }
  if (x < -s || y < -s || x > board.inner_cols * s || y > board.inner_rows * s)
    return options.light;
  const auto a = static_cast<long>(std::floor(x / s)) + 1;
  const auto b = static_cast<long>(std::floor(y / s)) + 1;
  return ((a + b) % 2 == 0) ? options.dark : options.light;
}

namespace {

// Per-pixel Gaussian noise from a hash of (seed, pixel): the same image on any thread count.
double pixel_noise(std::uint64_t seed, std::uint64_t index) {
  auto mix = [](std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  const std::uint64_t h1 = mix(seed * 0x9E3779B97F4A7C15ull + index * 2 + 1);
  const std::uint64_t h2 = mix(h1 + 0x9E3779B97F4A7C15ull);
  const double u1 = (static_cast<double>(h1 >> 11) + 1.0) * (1.0 / 9007199254740993.0);
  const double u2 = static_cast<double>(h2 >> 11) * (1.0 / 9007199254740992.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace

ImageRGB8 render_checkerboard(const Checkerboard& board, const CameraModel& camera,
                              const Pose& T_cam_board, const TargetRenderOptions& options) {
  ImageRGB8 image(camera.width, camera.height);
  // Rays in the board frame: the board plane is z = 0 there.
  const Pose T_board_cam = T_cam_board.inverse();
  const Eigen::Matrix3d R = T_board_cam.linear();
  const Eigen::Vector3d o = T_board_cam.translation();
  const int n = std::max(1, options.supersample);
  auto render_rows = [&](std::uint32_t v_begin, std::uint32_t v_end) {
    for (std::uint32_t v = v_begin; v < v_end; ++v) {
      for (std::uint32_t u = 0; u < camera.width; ++u) {
        double acc = 0;
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            double x = 0, y = 0;
            undistort_normalized(camera.distortion,
                                 (u + (sx + 0.5) / n - 0.5 - camera.cx) / camera.fx,
                                 (v + (sy + 0.5) / n - 0.5 - camera.cy) / camera.fy, x, y);
            const Eigen::Vector3d ray = R * Eigen::Vector3d(x, y, 1.0);
            double value = options.background;
            if (std::abs(ray.z()) > 1e-12) {
              const double t = -o.z() / ray.z();
              if (t > 0)
                value =
                    checkerboard_value(board, o.x() + t * ray.x(), o.y() + t * ray.y(), options);
            }
            acc += value;
          }
        }
        double grey = acc / (n * n);
        if (options.noise_sigma > 0) {
          grey +=
              options.noise_sigma * pixel_noise(options.seed, std::uint64_t{v} * camera.width + u);
        }
        const auto g = static_cast<std::uint8_t>(std::clamp(std::lround(grey), 0L, 255L));
        std::uint8_t* px = image.at(u, v);
        px[0] = px[1] = px[2] = g;
      }
    }
  };
  parallel_for(camera.height, 8, [&](std::size_t begin, std::size_t end) {
    render_rows(static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(end));
  });
  return image;
}

std::vector<float> render_checkerboard_amplitude(const Checkerboard& board,
                                                 const CameraModel& camera, const Pose& T_cam_board,
                                                 const AmplitudeRenderOptions& options) {
  std::vector<float> amplitude(std::size_t{camera.width} * camera.height, 0.0f);
  const Pose T_board_cam = T_cam_board.inverse();
  const Eigen::Matrix3d R = T_board_cam.linear();
  const Eigen::Vector3d o = T_board_cam.translation();
  const int n = std::max(1, options.supersample);
  parallel_for(camera.height, 8, [&](std::size_t v0, std::size_t v1) {
    for (std::size_t v = v0; v < v1; ++v) {
      for (std::uint32_t u = 0; u < camera.width; ++u) {
        double acc = 0;
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            double x = 0, y = 0;
            undistort_normalized(
                camera.distortion, (u + (sx + 0.5) / n - 0.5 - camera.cx) / camera.fx,
                (static_cast<double>(v) + (sy + 0.5) / n - 0.5 - camera.cy) / camera.fy, x, y);
            const Eigen::Vector3d ray = R * Eigen::Vector3d(x, y, 1.0).normalized();
            if (std::abs(ray.z()) < 1e-12) continue;
            const double t = -o.z() / ray.z();  // the unit ray's length to the plane: the range
            if (t <= 0) continue;
            const double grey =
                checkerboard_value(board, o.x() + t * ray.x(), o.y() + t * ray.y(), options.board);
            acc += options.amplitude_at_1m * (grey / 255.0) * std::abs(ray.z()) / (t * t);
          }
        }
        double a = acc / (n * n);
        a += options.noise_fraction * a * pixel_noise(options.seed, v * camera.width + u);
        amplitude[v * camera.width + u] = static_cast<float>(std::max(a, 0.0));
      }
    }
  });
  return amplitude;
}

}  // namespace stepmap::sim
