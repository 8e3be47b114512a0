#include "stepmap/apps/demo_pictures.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stepmap/core/image_io.h"

namespace stepmap::apps {

namespace {

// A band under the floor that says what the colours are (BGR, as drawn above).
void add_legend(cv::Mat& image) {
  const int band = 28;
  cv::Mat out(image.rows + band, image.cols, image.type(), cv::Scalar(45, 45, 45));
  image.copyTo(out(cv::Rect(0, 0, image.cols, image.rows)));
  struct Entry {
    const char* text;
    cv::Scalar colour;
    bool filled;
  };
  const Entry entries[] = {{"camera obstacle", cv::Scalar(60, 60, 190), true},
                           {"height > 5 cm", cv::Scalar(200, 70, 50), true},
                           {"plan", cv::Scalar(40, 220, 240), false},
                           {"steps", cv::Scalar(255, 255, 255), false},
                           {"goal", cv::Scalar(220, 40, 220), false}};
  int x = 8;
  const int y = image.rows + 7;
  for (const Entry& e : entries) {
    cv::rectangle(out, {x, y}, {x + 14, y + 12}, e.colour, e.filled ? cv::FILLED : 2);
    cv::putText(out, e.text, {x + 19, y + 11}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
    int baseline = 0;
    x += 19 + cv::getTextSize(e.text, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline).width + 14;
  }
  image = out;
}

}  // namespace

Picture draw_floor(const FloorMosaic& mosaic, const OccupancyGrid& occupancy,
                   const HeightMap& heights, const RobotModel& robot,
                   const std::vector<planner::Footstep>& plan,
                   const std::vector<std::array<double, 3>>& taken, const planner::Stance* goal) {
  const GridSpec& g = mosaic.grid;
  const ImageRGB8 floor = mosaic_to_image(mosaic);
  Picture pic;
  cv::Mat small(static_cast<int>(g.height), static_cast<int>(g.width), CV_8UC3);
  for (std::uint32_t r = 0; r < g.height; ++r) {
    for (std::uint32_t c = 0; c < g.width; ++c) {
      const std::uint8_t* px = floor.at(c, r);
      const std::uint32_t j = g.height - 1 - r;  // image row 0 = the highest y
      const std::size_t cell = g.index(c, j);
      double b = px[2], gr = px[1], rd = px[0];
      if (occupancy.cells[cell] == kOccOccupied) rd = 0.5 * rd + 127, gr *= 0.5, b *= 0.5;
      const float h = heights.height[cell];
      if (std::isfinite(h) && h > 0.05f) b = 0.4 * b + 150, gr *= 0.5, rd *= 0.4;
      small.at<cv::Vec3b>(static_cast<int>(r), static_cast<int>(c)) =
          cv::Vec3b(static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(gr),
                    static_cast<std::uint8_t>(rd));
    }
  }
  cv::resize(small, pic.image, {}, pic.scale, pic.scale, cv::INTER_NEAREST);
  auto to_px = [&](double x, double y) {
    return cv::Point(
        static_cast<int>(std::lround((x - g.x0) / g.resolution * pic.scale)),
        static_cast<int>(std::lround((g.y0 + g.height_m() - y) / g.resolution * pic.scale)));
  };
  auto sole = [&](double x, double y, double yaw, const cv::Scalar& colour, int thickness) {
    const Eigen::Rotation2Dd R(yaw);
    std::vector<cv::Point> pts;
    for (const auto& c : {Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, -1),
                          Eigen::Vector2d(1, -1)}) {
      const Eigen::Vector2d p =
          Eigen::Vector2d(x, y) +
          R * Eigen::Vector2d(c.x() * robot.foot_length / 2, c.y() * robot.foot_width / 2);
      pts.push_back(to_px(p.x(), p.y()));
    }
    cv::polylines(pic.image, pts, true, colour, thickness);
  };
  for (const auto& s : taken) sole(s[0], s[1], s[2], cv::Scalar(255, 255, 255), 1);
  for (const planner::Footstep& s : plan)
    sole(s.pose.x, s.pose.y, s.pose.theta, cv::Scalar(40, 220, 240), 1);
  if (goal) {
    sole(goal->left.x, goal->left.y, goal->left.theta, cv::Scalar(220, 40, 220), 2);
    sole(goal->right.x, goal->right.y, goal->right.theta, cv::Scalar(220, 40, 220), 2);
  }
  add_legend(pic.image);
  return pic;
}

void FloorFilm::add(const Picture& picture, std::uint32_t k, bool keyframe) {
  namespace fs = std::filesystem;
  if (video_) {
    // H.264 in 4:2:0 wants even sides: the picture is padded by a row or column if need be.
    cv::Mat frame = picture.image;
    if (frame.cols % 2 || frame.rows % 2)
      cv::copyMakeBorder(picture.image, frame, 0, frame.rows % 2, 0, frame.cols % 2,
                         cv::BORDER_REPLICATE);
    if (!writer_.isOpened()) {
      // H.264 ('avc1') is what browsers and previews play; MPEG-4 Part 2 ('mp4v') they do not,
      // so without an H.264 encoder there is no video at all rather than one that shows nothing.
      const std::string path = (fs::path(out_) / "demo.mp4").string();
      writer_.open(path, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), 4.0, frame.size());
      if (!writer_.isOpened()) {
        std::error_code ec;
        fs::remove(path, ec);
        spdlog::warn(
            "demo: no H.264 encoder (OpenCV's FFmpeg with libx264) here: no demo.mp4, "
            "keyframes only");
        video_ = false;
      }
    }
    if (writer_.isOpened()) {
      writer_.write(frame);
      ++video_frames_;
    }
  }
  if (keyframe) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%03u.png", k);
    cv::imwrite((fs::path(out_) / name).string(), picture.image);
  }
}

}  // namespace stepmap::apps
