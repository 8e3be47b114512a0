#pragma once
// The sensor-to-mocap clock offset of a moving head camera, estimated from its own frames.
//
// Paper 000 (section VI) tuned this offset by hand. A wrong offset places each frame at the pose
// the head had a few milliseconds earlier or later. While the head's velocity changes (a walking
// robot's head bobs and sways with every step), two frames that see the same floor then disagree
// about its colour. The estimate is the offset that minimises that disagreement. It compares pairs
// of frames a few frames apart, on floor points that both frames see and the robot's body hides
// in neither. The search is coarse first, then fine around the coarse minimum, refined by a
// parabola. Its uncertainty comes from a block bootstrap over the frames: blocks of consecutive
// frames are resampled, because neighbouring pairs share the same motion.
//
// Points whose best disagreement over the whole search stays large are dropped: no offset
// explains them. They are points off the floor plane (a box's side, warped as if it were floor)
// or points that change between the two frames. The rest of the cost is the mean squared colour
// difference over the kept points.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_body.h"

namespace stepmap::localize {

struct OffsetFrame {
  ImageRGB8View image;
  double stamp = 0;           // the sensor's clock [s]
  std::vector<BodyBox> body;  // the robot's boxes near this time (the floor they hide is left out)
};

struct ClockOffsetOptions {
  double centre_s = 0.0;          // the search is centre ± half_range
  double half_range_s = 0.1;      // [s]
  double coarse_step_s = 0.004;   // [s]
  double fine_step_s = 0.0005;    // [s], over the coarse minimum ± 2 coarse steps
  double floor_spacing_m = 0.02;  // spacing of the sampled floor points
  double max_range_m = 4.0;       // floor points farther from the camera are not sampled
  // Frame b is the frame nearest to frame a's stamp plus each of these [s]. A walking head's
  // velocity changes most over half its sway period (one step cycle, about 0.8 s). Frames a few
  // hundred milliseconds apart disagree most at a wrong offset. Consecutive frames move alike
  // and hardly tell the offset.
  std::vector<double> pair_gaps_s{0.27, 0.53, 0.8};
  double border_px = 6;         // sampled points stay this far inside both images
  double body_margin_m = 0.05;  // the body boxes, grown (they are taken at the nominal offset)
  double outlier_rms = 30;      // [colour levels per channel]: the drop rule above
  std::uint32_t bootstrap_rounds = 200;
  double block_s = 1.0;  // bootstrap blocks: pairs whose first frames fall in the same second
  std::uint64_t seed = 1;
  // Where the floor is not flat (a height map's boxes and steps, grown by a margin): floor
  // points there are left out. Warped as if they were floor, the tops and sides of what stands
  // on it disagree between frames at every offset, and pull the estimate (8.6 ms over 10 s of
  // `lab`). Empty: every point is taken as floor.
  std::function<bool(double x, double y)> off_floor;
};

struct ClockOffsetEstimate {
  double offset_s = 0;  // sensor-to-mocap: t_mocap = t_sensor + offset
  double sigma_s = 0;   // the bootstrap standard deviation
  std::size_t pairs = 0, points = 0, dropped_points = 0;
  std::vector<double> coarse_offsets, coarse_cost;  // cost: mean squared difference per point
  std::vector<double> fine_offsets, fine_cost;
};

// The pose of the camera at a mocap time (from the head's pose history and T_body_sensor), or why
// it is unknown there.
using CameraPoseAt = std::function<Result<Pose>(double t_mocap)>;

// Frames in time order. Errors: fewer than two frames of the camera's size, stamps out of order,
// no pair of frames with a shared view of the floor at every searched offset, a cost that does
// not change with the offset (the camera did not move), or a minimum at the end of the search
// (widen it).
Result<ClockOffsetEstimate> estimate_clock_offset(const CameraModel& camera,
                                                  std::span<const OffsetFrame> frames,
                                                  const CameraPoseAt& T_world_cam_at,
                                                  const ClockOffsetOptions& options = {});

}  // namespace stepmap::localize
