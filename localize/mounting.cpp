#include "stepmap/localize/mounting.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "stepmap/core/blobs.h"

namespace stepmap::localize {

std::vector<Eigen::Vector2d> class_outline(const ImageRGB8View& image, const ColourClass& cls,
                                           std::span<const ColourClass> others,
                                           std::uint32_t border, std::size_t min_blob_pixels) {
  std::vector<Eigen::Vector2d> out;
  const std::uint32_t w = image.width, h = image.height;
  if (w == 0 || h == 0 || image.pixels.size() != std::size_t{w} * h * 3) return out;
  std::vector<std::uint32_t> mask(std::size_t{w} * h, 0);
  std::vector<std::uint8_t> other(std::size_t{w} * h, 0);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    const std::uint8_t* p = &image.pixels[i * 3];
    const Yuv yuv = rgb_to_yuv(p[0], p[1], p[2]);
    mask[i] = cls.contains(yuv) ? 1 : 0;
    for (const ColourClass& c : others) {
      if (!mask[i] && c.name != cls.name && c.contains(yuv)) other[i] = 1;
    }
  }
  const auto other_near = [&](std::int64_t x, std::int64_t y, int dx, int dy) {
    for (int k = 0; k <= 3; ++k) {
      const std::int64_t px = x + k * dx, py = y + k * dy;
      if (px < 0 || py < 0 || px >= w || py >= h) return false;
      if (other[static_cast<std::size_t>(py) * w + static_cast<std::size_t>(px)]) return true;
    }
    return false;
  };
  std::uint32_t count = 0;
  const auto labels = label_components(mask, w, h, count);
  if (count == 0) return out;
  std::vector<std::size_t> size(count + 1, 0);
  for (std::uint32_t l : labels) ++size[l];
  size[0] = 0;
  const auto largest =
      static_cast<std::uint32_t>(std::max_element(size.begin(), size.end()) - size.begin());
  if (size[largest] < min_blob_pixels) return out;
  const auto inside = [&](std::int64_t x, std::int64_t y) {
    return labels[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] == largest;
  };
  // The blob's outer boundary only: the pixels outside it that connect to the image's edge
  // (4-neighbours). Holes inside it (speckle, a marker, another patch showing through) are not
  // its outline.
  std::vector<std::uint8_t> exterior(std::size_t{w} * h, 0);
  std::vector<std::size_t> stack;
  const auto seed = [&](std::uint32_t x, std::uint32_t y) {
    const std::size_t i = std::size_t{y} * w + x;
    if (!exterior[i] && labels[i] != largest) {
      exterior[i] = 1;
      stack.push_back(i);
    }
  };
  for (std::uint32_t x = 0; x < w; ++x) {
    seed(x, 0);
    seed(x, h - 1);
  }
  for (std::uint32_t y = 0; y < h; ++y) {
    seed(0, y);
    seed(w - 1, y);
  }
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    stack.pop_back();
    const auto x = static_cast<std::uint32_t>(i % w), y = static_cast<std::uint32_t>(i / w);
    if (x > 0) seed(x - 1, y);
    if (x + 1 < w) seed(x + 1, y);
    if (y > 0) seed(x, y - 1);
    if (y + 1 < h) seed(x, y + 1);
  }
  for (std::uint32_t y = border; y + border < h; ++y) {
    for (std::uint32_t x = border; x + border < w; ++x) {
      if (!inside(x, y)) continue;
      const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const std::int64_t nx = std::int64_t{x} + dx[k], ny = std::int64_t{y} + dy[k];
        // A neighbour of another colour that is not itself at the image edge.
        if (nx < border || ny < border || nx + border >= w || ny + border >= h) continue;
        if (!exterior[static_cast<std::size_t>(ny) * w + static_cast<std::size_t>(nx)]) continue;
        if (other_near(nx, ny, dx[k], dy[k])) continue;
        out.emplace_back(x + 0.5 * dx[k], y + 0.5 * dy[k]);
      }
    }
  }
  return out;
}

namespace {

// Exp of a twist [rho, phi] (first-order coupling is enough for the small steps taken here, but
// the exact SE(3) exponential costs nothing more).
Pose exp_twist(const Eigen::Matrix<double, 6, 1>& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), phi = xi.tail<3>();
  const double angle = phi.norm();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity(), V = Eigen::Matrix3d::Identity();
  if (angle > 1e-12) {
    const Eigen::Vector3d a = phi / angle;
    Eigen::Matrix3d K;
    K << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
    R = Eigen::AngleAxisd(angle, a).toRotationMatrix();
    V = Eigen::Matrix3d::Identity() + (1 - std::cos(angle)) / angle * K +
        (angle - std::sin(angle)) / angle * K * K;
  }
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = V * rho;
  return T;
}

// Signed distance from (x, y) to the edge of the rectangle |x| <= a, |y| <= b.
double rectangle_distance(double x, double y, double a, double b) {
  const double qx = std::abs(x) - a, qy = std::abs(y) - b;
  const double outside = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
  return outside + std::min(std::max(qx, qy), 0.0);
}

struct Ray {
  Eigen::Vector3d direction_cam;  // undistorted, z = 1
  std::size_t frame;
};

// The outline point's distance off the obstacle's edge with the camera at T_world_cam; NaN when
// its ray does not meet the floor ahead.
double residual(const Ray& ray, const Pose& T_world_cam, const Pose& T_obstacle_world, double a,
                double b, double top) {
  const Eigen::Vector3d d = T_world_cam.linear() * ray.direction_cam;
  const Eigen::Vector3d eye = T_world_cam.translation();
  if (!(d.z() < -1e-9) || !(eye.z() > top)) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d hit = eye - (eye.z() - top) / d.z() * d;
  const Eigen::Vector3d local = T_obstacle_world * hit;
  return rectangle_distance(local.x(), local.y(), a, b);
}

}  // namespace

Result<MountingFit> refine_mounting(const CameraModel& camera,
                                    std::span<const MountingFrame> frames,
                                    const Pose& T_body_sensor, const MountingOptions& o) {
  STEPMAP_TRY(validate(camera));
  if (!(o.length > 0) || !(o.width > 0) || !std::isfinite(o.length) || !std::isfinite(o.width) ||
      !(o.height >= 0) || !std::isfinite(o.height)) {
    return make_error(
        "mounting: the obstacle needs a positive length and width, and a height "
        "of zero or more");
  }
  const double a = o.length / 2, b = o.width / 2;
  std::vector<Ray> rays;
  std::vector<Pose> T_obstacle_world(frames.size());
  std::size_t outlined = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    T_obstacle_world[f] = frames[f].T_world_obstacle.inverse();
    outlined += !frames[f].outline.empty();
    for (const Eigen::Vector2d& p : frames[f].outline) {
      double x = 0, y = 0;
      undistort_normalized(camera.distortion, (p.x() - camera.cx) / camera.fx,
                           (p.y() - camera.cy) / camera.fy, x, y);
      rays.push_back({Eigen::Vector3d(x, y, 1.0), f});
    }
  }
  if (outlined == 0) return make_error("mounting: no frame shows the obstacle's outline");
  if (rays.size() < 60) {
    return make_error("mounting: " + std::to_string(rays.size()) +
                      " outline points are too few to fix the mounting's 6 parameters");
  }
  const auto residuals = [&](const Pose& mounting, std::vector<double>& r) {
    r.resize(rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Ray& ray = rays[i];
      r[i] = residual(ray, frames[ray.frame].T_world_body * mounting, T_obstacle_world[ray.frame],
                      a, b, o.height);
    }
  };
  // Huber first; then Tukey's biweight, whose weight falls to zero at tukey_c: the covered parts
  // of an outline lie inside the rectangle, all on one side, and a weight that stays positive
  // (Huber's) lets them pull the fit.
  double tukey_c = 0;
  const auto weight = [&](double r) {
    if (tukey_c > 0) {
      const double u = r / tukey_c;
      return std::abs(u) < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
    }
    return std::abs(r) <= o.huber_m ? 1.0 : o.huber_m / std::abs(r);
  };
  std::vector<char> keep(rays.size());
  const auto select = [&](const std::vector<double>& r) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      keep[i] = std::isfinite(r[i]) && std::abs(r[i]) <= o.reject_m;
    }
  };

  // The numerical Jacobian's columns at `mounting`: one residual pass per parameter; row i is
  // then (columns[k][i] - r[i]) / kStep.
  constexpr double kStep = 1e-6;
  std::array<std::vector<double>, 6> columns;
  const auto jacobian_at = [&](const Pose& mounting) {
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();
      xi[k] = kStep;
      residuals(mounting * exp_twist(xi), columns[static_cast<std::size_t>(k)]);
    }
  };
  const auto jacobian_row = [&](const std::vector<double>& r, std::size_t i) {
    Eigen::Matrix<double, 6, 1> J;
    for (int k = 0; k < 6; ++k) J[k] = (columns[static_cast<std::size_t>(k)][i] - r[i]) / kStep;
    return J;
  };

  // Levenberg-Marquardt on the weighted squares, from `start`.
  const auto fit_from = [&](const Pose& start) -> Result<Pose> {
    Pose mounting = start;
    std::vector<double> r, shifted;
    double lambda = 1e-6;
    for (std::uint32_t it = 0; it < o.iterations; ++it) {
      residuals(mounting, r);
      select(r);
      jacobian_at(mounting);
      Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> gradient = Eigen::Matrix<double, 6, 1>::Zero();
      std::size_t n = 0;
      double cost = 0;
      for (std::size_t i = 0; i < r.size(); ++i) {
        if (!keep[i]) continue;
        const Eigen::Matrix<double, 6, 1> J = jacobian_row(r, i);
        if (!J.allFinite()) continue;
        const double w = weight(r[i]);
        normal += w * J * J.transpose();
        gradient += w * J * r[i];
        cost += w * r[i] * r[i];
        ++n;
      }
      if (n < 60) {
        return make_error("mounting: only " + std::to_string(n) + " outline points lie within " +
                          std::to_string(o.reject_m) +
                          " m of the obstacle's edge (a wrong size, class or clock offset?)");
      }
      Eigen::Matrix<double, 6, 6> damped = normal;
      damped.diagonal() *= 1 + lambda;
      const Eigen::Matrix<double, 6, 1> step = -damped.ldlt().solve(gradient);
      if (!step.allFinite()) return make_error("mounting: the fit is degenerate");
      const Pose candidate = mounting * exp_twist(step);
      residuals(candidate, shifted);
      double new_cost = 0;
      for (std::size_t i = 0; i < shifted.size(); ++i) {
        if (keep[i] && std::isfinite(shifted[i]))
          new_cost += weight(shifted[i]) * shifted[i] * shifted[i];
      }
      if (new_cost <= cost) {
        mounting = candidate;
        lambda = std::max(lambda / 10, 1e-9);
        // Converged: steps of a micrometre and a microradian, or no relative gain left.
        if ((step.head<3>().norm() < 1e-6 && step.tail<3>().norm() < 1e-6) ||
            cost - new_cost < 1e-10 * cost) {
          return mounting;
        }
      } else {
        lambda *= 10;
        if (lambda > 1e6) return mounting;  // no step lowers the cost: a minimum
      }
    }
    return make_error("mounting: the fit did not converge in " + std::to_string(o.iterations) +
                      " iterations");
  };

  auto mounting = fit_from(T_body_sensor);
  if (!mounting) return mounting.error();
  std::vector<double> r;
  for (std::uint32_t round = 0; round < o.robust_rounds; ++round) {
    // The scale from the kept points' median absolute residual.
    residuals(*mounting, r);
    select(r);
    std::vector<double> magnitude;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (keep[i]) magnitude.push_back(std::abs(r[i]));
    }
    if (magnitude.size() < 60) break;
    std::nth_element(magnitude.begin(),
                     magnitude.begin() + static_cast<std::ptrdiff_t>(magnitude.size() / 2),
                     magnitude.end());
    tukey_c = std::max(4.685 * 1.4826 * magnitude[magnitude.size() / 2], o.min_tukey_m);
    mounting = fit_from(*mounting);
    if (!mounting) return mounting.error();
  }
  MountingFit out;
  out.T_body_sensor = *mounting;
  std::vector<double> r0;
  residuals(*mounting, r);
  select(r);
  residuals(T_body_sensor, r0);
  const auto rms_of = [&](const std::vector<double>& v) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!keep[i] || !std::isfinite(v[i])) continue;
      sum += v[i] * v[i];
      ++n;
    }
    return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
  };
  out.rms_after_m = rms_of(r);
  out.rms_before_m = rms_of(r0);
  out.points = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
  out.frames = outlined;
  // Covariance by the sandwich, clustered by second of the recording: a frame's points share
  // its head and obstacle poses' errors, and the smoothed tracks carry them on to the frames
  // around it, so points (or frames) are not independent. (J^T W J)^-1 alone, as if they were,
  // said 0.2 mm where seeds differ by 3 mm.
  {
    jacobian_at(*mounting);
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    std::map<long, Eigen::Matrix<double, 6, 1>> scores;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Matrix<double, 6, 1> J = jacobian_row(r, i);
      if (!J.allFinite()) continue;
      const double w = weight(r[i]);
      H += w * J * J.transpose();
      const auto cluster = static_cast<long>(std::floor(frames[rays[i].frame].stamp));
      auto [it, fresh] = scores.try_emplace(cluster, Eigen::Matrix<double, 6, 1>::Zero());
      it->second += w * J * r[i];
    }
    Eigen::Matrix<double, 6, 6> meat = Eigen::Matrix<double, 6, 6>::Zero();
    for (const auto& [cluster, g] : scores) meat += g * g.transpose();
    const double n = static_cast<double>(scores.size());
    if (n > 1) meat *= n / (n - 1);
    const Eigen::Matrix<double, 6, 6> H_inv =
        H.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
    const Eigen::Matrix<double, 6, 6> covariance = H_inv * meat * H_inv;
    for (int k = 0; k < 6; ++k) {
      out.sigma[static_cast<std::size_t>(k)] = std::sqrt(std::max(0.0, covariance(k, k)));
    }
    out.clusters = scores.size();
  }
  return out;
}

}  // namespace stepmap::localize
