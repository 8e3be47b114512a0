#pragma once
// Checks shared by every consumer of a camera frame (kernel wrappers and reference alike), so a
// bad frame is refused with the same message whichever backend runs.
#include <cstddef>
#include <cstdint>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"

namespace stepmap {

// The image matches the calibration's size and holds width*height*3 bytes; the camera model and
// the pose are valid; the camera centre is above the floor (z > 0): a camera at or below the
// floor plane sees no floor from above and its warp is meaningless.
Status check_floor_camera_frame(const CameraModel& camera, const ImageRGB8View& image,
                                const Pose& T_world_cam, const GridSpec& grid);

}  // namespace stepmap
