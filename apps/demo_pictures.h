#pragma once
// The demo's pictures of the floor as the robot knows it, and the video and keyframes made of
// them.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "stepmap/core/floor_mosaic.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/planner/footstep.h"

namespace stepmap::apps {

struct Picture {
  cv::Mat image;  // BGR, the floor grid scaled
  int scale = 3;
};

// The floor as the robot knows it: the mosaic, obstacles tinted red (camera) and blue (depth
// heights over 5 cm), the plan's soles yellow, the steps taken white, the goal magenta; a legend
// band under it says so.
Picture draw_floor(const FloorMosaic& mosaic, const OccupancyGrid& occupancy,
                   const HeightMap& heights, const RobotModel& robot,
                   const std::vector<planner::Footstep>& plan,
                   const std::vector<std::array<double, 3>>& taken, const planner::Stance* goal);

// An H.264 MP4 (`avc1`, 4:2:0, sides padded to even) of pictures at 4 frames a second, opened at
// the first; without an H.264 encoder, a warning and keyframes only, never a video browsers do not
// play. Keyframes as `step_NNN.png`, in the folder `out`.
class FloorFilm {
 public:
  FloorFilm(std::string out, bool video) : out_(std::move(out)), video_(video) {}
  // Whether a picture would be kept: a keyframe, or a frame of a video that can be written.
  bool wants(bool keyframe) const { return video_ || keyframe; }
  void add(const Picture& picture, std::uint32_t k, bool keyframe);
  std::uint32_t video_frames() const { return video_frames_; }  // written to demo.mp4

 private:
  std::string out_;
  bool video_;
  cv::VideoWriter writer_;
  std::uint32_t video_frames_ = 0;
};

}  // namespace stepmap::apps
