#pragma once
// The time-of-flight camera's per-pixel offset mask (paper 000, IV-A): frames of a flat wall at
// a known pose, averaged pixel by pixel against the range the plane predicts. The mask holds
// for the range interval it was measured at (the offset depends on range), which the
// calibration file records beside it.
#include <Eigen/Core>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/depth_image.h"

namespace stepmap::calib {

struct TofOffsetOptions {
  std::size_t min_frames = 10;  // valid samples a pixel needs; fewer leaves its offset NaN
};

// The wall is the plane n . x = distance in the camera frame (n a unit normal pointing away from
// the camera; a wall facing the sensor squarely is n = (0, 0, 1)). Returns offset = mean measured
// radial range - the plane's radial range, per pixel; NaN where the pixel saw too few valid
// samples or its ray misses the plane.
Result<std::vector<float>> estimate_tof_offsets(const std::vector<DepthImage>& frames,
                                                const CameraModel& camera,
                                                const Eigen::Vector3d& wall_normal,
                                                double wall_distance,
                                                const TofOffsetOptions& options = {});

}  // namespace stepmap::calib
