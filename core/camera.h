#pragma once
// CameraModel: pinhole intrinsics with OpenCV's distortion model (radial k1..k6 in rational form,
// tangential p1, p2), in OpenCV's coefficient order (k1, k2, p1, p2, k3, k4, k5, k6). Thin-prism
// and tilt terms (OpenCV's 12- and 14-coefficient models) are not supported and are rejected when
// a calibration carries them.
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>

#include "stepmap/base/result.h"

namespace stepmap {

struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0;

  std::array<double, 8> as_opencv() const { return {k1, k2, p1, p2, k3, k4, k5, k6}; }
};

struct CameraModel {
  std::uint32_t width = 0;   // image columns [px]
  std::uint32_t height = 0;  // image rows [px]
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Distortion distortion{};
};

inline constexpr std::uint32_t kMaxImageSide = 16384;

// Builds the distortion from OpenCV's coefficient vector (4, 5 or 8 entries); 12 or 14 entries
// (thin prism, tilt) are refused unless those extra terms are all zero.
Result<Distortion> distortion_from_opencv(std::span<const double> coefficients);

// Checks image size, positive finite focal lengths, finite principal point and coefficients.
Status validate(const CameraModel& camera);

// The radial factor (1 + k1 r2 + k2 r4 + k3 r6) / (1 + k4 r2 + k5 r4 + k6 r6) at r2 = x^2 + y^2.
double radial_factor(const Distortion& d, double r2);

// Normalised distorted (xd, yd) -> undistorted (x, y) by fixed-point iteration, as OpenCV's
// undistortPoints does; it stops once an iteration moves less than 1e-15, and converges inside
// the fold radius (callers that care re-distort the result to check).
void undistort_normalized(const Distortion& d, double xd, double yd, double& x, double& y,
                          int max_iterations = 30);

// Normalised undistorted (x, y) -> normalised distorted (xd, yd), OpenCV's forward model.
void distort_normalized(const Distortion& d, double x, double y, double& xd, double& yd);

// Squared normalised radius beyond which the radial map r -> r * radial_factor(r^2) stops
// increasing (strong barrel distortion folds the far field back into the image) or its
// denominator reaches zero. Points at or beyond it must not be projected. Infinity when the map
// increases over the whole searched range (r <= kFoldSearchRadius, about 87 degrees off axis).
double fold_radius_sq(const Distortion& d);
inline constexpr double kFoldSearchRadius = 20.0;

std::string to_string(const CameraModel& camera);

}  // namespace stepmap
