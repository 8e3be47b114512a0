#pragma once
// The frames `stepmap calibrate mounting` fits a head camera's mounting to: the head camera's
// frames of the recording (which must ride on a mocap body), and for each camera frame the head's
// and the obstacle's smoothed mocap poses at its time and the obstacle's outline in the image, less
// the outline points whose floor the robot's own legs hide (under the current mounting). A frame
// without both poses, with an unreadable image or one of the wrong size, or with no outline left is
// skipped (the unreadable and wrong-size ones with a warning); the rest come back in the
// recording's order.
#include <cstddef>
#include <vector>

#include "stepmap/apps/calibrate.h"
#include "stepmap/base/result.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/recording.h"
#include "stepmap/localize/mounting.h"
#include "stepmap/localize/pose_history.h"
#include "stepmap/localize/sensor_frames.h"

namespace stepmap::apps {

// The head camera (`o.sensor`, else the recording's first camera) frame by frame, with the
// robot's body per frame (`o.robot`) when the recording has robot.csv; an error when the camera
// is not on a mocap body.
Result<localize::SensorFrames> head_camera_frames(const Recording& recording,
                                                  const CalibrateMountingOptions& o);

// `cls` is the obstacle's colour class among `classes`; `head_windows` and `obstacle_windows`
// are the two tracks' smoothing windows. Adds the outline points the legs hide to `hidden`.
std::vector<localize::MountingFrame> collect_mounting_frames(
    const localize::SensorFrames& sensor, const localize::PoseHistory& obstacle_track,
    const localize::SmoothingWindows& head_windows,
    const localize::SmoothingWindows& obstacle_windows, const ColourClass& cls,
    const std::vector<ColourClass>& classes, const CalibrateMountingOptions& o,
    std::size_t& hidden);

}  // namespace stepmap::apps
