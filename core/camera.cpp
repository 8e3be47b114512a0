#include "stepmap/core/camera.h"

#include <cmath>
#include <sstream>

namespace stepmap {

Result<Distortion> distortion_from_opencv(std::span<const double> c) {
  const std::size_t n = c.size();
  if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    return make_error("distortion must have 0, 4, 5, 8, 12 or 14 coefficients, got " +
                      std::to_string(n));
  }
  for (std::size_t i = 8; i < n; ++i) {
    if (c[i] != 0.0) {
      return make_error("distortion coefficient " + std::to_string(i) +
                        " (thin prism / tilt) is non-zero; stepmap supports the 8-term model only");
    }
  }
  Distortion d;
  double* fields[8] = {&d.k1, &d.k2, &d.p1, &d.p2, &d.k3, &d.k4, &d.k5, &d.k6};
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 8); ++i) *fields[i] = c[i];
  return d;
}

Status validate(const CameraModel& camera) {
  if (camera.width == 0 || camera.height == 0 || camera.width > kMaxImageSide ||
      camera.height > kMaxImageSide) {
    return make_error("camera image size must be 1.." + std::to_string(kMaxImageSide) +
                      " per side, got " + std::to_string(camera.width) + "x" +
                      std::to_string(camera.height));
  }
  if (!(camera.fx > 0) || !(camera.fy > 0) || !std::isfinite(camera.fx) ||
      !std::isfinite(camera.fy)) {
    return make_error("camera focal lengths must be positive and finite: " + to_string(camera));
  }
  if (!std::isfinite(camera.cx) || !std::isfinite(camera.cy)) {
    return make_error("camera principal point must be finite: " + to_string(camera));
  }
  for (double v : camera.distortion.as_opencv()) {
    if (!std::isfinite(v)) return make_error("camera distortion coefficients must be finite");
  }
  return ok_status();
}

double radial_factor(const Distortion& d, double r2) {
  const double r4 = r2 * r2;
  const double r6 = r4 * r2;
  return (1.0 + d.k1 * r2 + d.k2 * r4 + d.k3 * r6) / (1.0 + d.k4 * r2 + d.k5 * r4 + d.k6 * r6);
}

void distort_normalized(const Distortion& d, double x, double y, double& xd, double& yd) {
  const double r2 = x * x + y * y;
  const double radial = radial_factor(d, r2);
  xd = x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x);
  yd = y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y;
}

double fold_radius_sq(const Distortion& d) {
  // The radial map g(r) = r * f(r^2) is scanned outward; the fold is where g stops increasing or
  // f's denominator stops being positive. A step of 1e-3 in r resolves any fold a real lens has
  // (their radial polynomials vary on a scale of 0.1 in r); bisection then pins it to ~1e-12.
  auto denominator = [&](double r) {
    const double r2 = r * r;
    return 1.0 + d.k4 * r2 + d.k5 * r2 * r2 + d.k6 * r2 * r2 * r2;
  };
  auto g = [&](double r) {
    return r * radial_factor(d, r * r);
  };
  auto folded = [&](double r_prev, double r) {
    return denominator(r) <= 0.0 || !(g(r) > g(r_prev));
  };
  constexpr double kStep = 1e-3;
  double prev = 0.0;
  for (double r = kStep; r <= kFoldSearchRadius; r += kStep) {
    if (folded(prev, r)) {
      // g increases on [0, prev] and not on [prev, r]: the fold lies in (prev - kStep, r].
      double lo = std::max(0.0, prev - kStep);
      double hi = r;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double h = 1e-9 * std::max(1.0, mid);
        const bool ok = denominator(mid + h) > 0.0 && g(mid + h) > g(mid);
        (ok ? lo : hi) = mid;
      }
      return lo * lo;
    }
    prev = r;
  }
  return std::numeric_limits<double>::infinity();
}

void undistort_normalized(const Distortion& d, double xd, double yd, double& x, double& y,
                          int max_iterations) {
  x = xd;
  y = yd;
  for (int it = 0; it < max_iterations; ++it) {
    const double r2 = x * x + y * y;
    const double radial = radial_factor(d, r2);
    const double dx = 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x);
    const double dy = d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y;
    const double x_next = (xd - dx) / radial;
    const double y_next = (yd - dy) / radial;
    const bool converged = std::abs(x_next - x) + std::abs(y_next - y) < 1e-15;
    x = x_next;
    y = y_next;
    if (converged) break;
  }
}

std::string to_string(const CameraModel& c) {
  std::ostringstream out;
  out << "CameraModel{" << c.width << "x" << c.height << ", fx=" << c.fx << ", fy=" << c.fy
      << ", cx=" << c.cx << ", cy=" << c.cy << ", k1=" << c.distortion.k1
      << ", k2=" << c.distortion.k2 << ", p1=" << c.distortion.p1 << ", p2=" << c.distortion.p2
      << ", k3=" << c.distortion.k3 << ", k4=" << c.distortion.k4 << ", k5=" << c.distortion.k5
      << ", k6=" << c.distortion.k6 << "}";
  return out.str();
}

}  // namespace stepmap
