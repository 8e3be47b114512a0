#pragma once
// The camera's mounting on its mocap body (T_body_sensor), refined from a mocap-tracked obstacle
// on the floor, as paper 000 did with a marker-equipped obstacle whose position the mocap gave.
//
// The obstacle is a rectangle of known size on the floor (its top at a known height), centred on
// its body's origin and aligned with its axes. In each frame, its outline in the image (the edge of
// its colour class's largest blob) is cast onto the floor through the camera pose under the current
// mounting, and taken into the obstacle's frame. There each outline point should lie on the
// rectangle's edge. The mounting that minimises the squared distances (Levenberg-Marquardt on a
// 6-DoF correction, T_body_sensor * Exp([rho, phi]), Huber-weighted; points more than 5 cm off are
// left out) is the refined one. A frame gives the outline as the image shows it. Where the robot's
// legs, the obstacle's marker mast or another patch hide part of it, the outline there is not the
// obstacle's. Those points lie inside the rectangle, all on one side, and a Huber weight lets
// them pull the fit (26 mm on `lab-dynamic`, whose crossing patch slides over the blue one).
// The fit is therefore redone with Tukey's biweight, whose weight falls to zero. Outline points
// against another colour class, or over the robot's body, are left out before the fit.
#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"

namespace stepmap::localize {

// The outline of the class's largest blob in the raw image: for each pixel of the blob beside a
// pixel outside it (4-neighbours) that connects to the image's edge, the point halfway between
// their centres (the edge). Pixels within `border` of the image edge give none (the image cuts
// the obstacle there), nor do edges against a pixel of one of the `others` classes within 3 px
// (another patch lies against or over the obstacle there).
std::vector<Eigen::Vector2d> class_outline(const ImageRGB8View& image, const ColourClass& cls,
                                           std::span<const ColourClass> others = {},
                                           std::uint32_t border = 2,
                                           std::size_t min_blob_pixels = 50);

struct MountingFrame {
  std::vector<Eigen::Vector2d> outline;  // distorted pixel coordinates
  Pose T_world_body;                     // the camera's mocap body at the frame's time
  Pose T_world_obstacle;                 // the obstacle's body at the frame's time
  double stamp = 0;                      // [s]: frames in the same second share their errors
};

struct MountingOptions {
  double length = 0, width = 0;  // the obstacle's size along its body's x and y [m]
  double height = 0;       // its top above the floor [m] (a mat's thickness: 3 mm is 4 mm at 2 m)
  double huber_m = 0.004;  // the weights' scale
  double reject_m = 0.05;  // points farther off the edge than this are left out
  std::uint32_t iterations = 50;
  // Then this many refits with Tukey's biweight, its scale 4.685 robust standard deviations of
  // the residuals (at least min_tukey_m).
  std::uint32_t robust_rounds = 3;
  double min_tukey_m = 0.004;
};

struct MountingFit {
  Pose T_body_sensor = Pose::Identity();
  double rms_before_m = 0, rms_after_m = 0;  // over the points kept at the end
  std::size_t frames = 0, points = 0;
  // Of [rho (m), phi (rad)]: the sandwich covariance, clustered by second (`clusters` of them).
  std::array<double, 6> sigma{};
  std::size_t clusters = 0;
};

// Errors: a rectangle without size, no frame with an outline, too few points to fix 6
// parameters, a fit that does not converge.
Result<MountingFit> refine_mounting(const CameraModel& camera,
                                    std::span<const MountingFrame> frames,
                                    const Pose& T_body_sensor, const MountingOptions& options);

}  // namespace stepmap::localize
