#pragma once
// Scalar oracle of the ground-plane warp, in double precision and written for clarity. Projects
// every cell itself from T_world_cam, K and the distortion (it does not share the kernel's cell ->
// camera map). Same meaning as shaders/warp_ground.comp. Never includes kernels/.
#include <cstdint>
#include <span>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_body.h"

namespace stepmap::reference {

enum class ProjectionOutcome {
  InImage,       // projects inside [0, W-1] x [0, H-1]: the cell is written
  BehindCamera,  // z_cam <= 0
  BeyondFold,    // r^2 >= fold radius^2 of the distortion
  OutsideImage,  // projects outside the image
};

struct FloorProjection {
  ProjectionOutcome outcome = ProjectionOutcome::OutsideImage;
  double u = 0, v = 0;  // distorted pixel coordinates (valid unless BehindCamera)
  double z_cam = 0;     // depth of the point in the camera
  double r2 = 0;        // squared normalised radius before distortion
};

// Projects the world point (X, Y, 0) into the raw (distorted) image: world -> camera by
// T_world_cam^-1, pinhole, OpenCV distortion, K. `fold_r2` is fold_radius_sq(distortion),
// passed in so a whole grid computes it once.
FloorProjection project_floor_point(const CameraModel& camera, const Pose& T_world_cam, double X,
                                    double Y, double fold_r2);

// Bilinear sample of channel c at (u, v) with OpenCV's pixel-centre convention (pixel (x, y) at
// integer coordinates), neighbours clamped to the image: u in [0, W-1], v in [0, H-1].
double sample_bilinear(const ImageRGB8View& image, double u, double v, int c);

// Warps one frame into `mosaic` (overwrite semantics): every cell whose centre projects inside the
// image gets the rounded bilinear colour and last_seen = frame_index; all other cells keep their
// values. Refuses bad frames (same checks as the kernel) without touching the mosaic.
// `occluders`: the robot's own boxes this frame, grown by `margin`; a cell whose line of sight
// from the camera centre passes through one shows the robot, not the floor, and is not written.
Status warp_ground(const ImageRGB8View& image, const CameraModel& camera, const Pose& T_world_cam,
                   std::uint32_t frame_index, FloorMosaic& mosaic,
                   std::span<const BodyBox> occluders = {}, double margin = 0.03);

}  // namespace stepmap::reference
