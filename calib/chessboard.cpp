#include "stepmap/calib/chessboard.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace stepmap::calib {

Result<BoardSpec> parse_board(std::string_view pattern, double square_m) {
  const auto x = pattern.find_first_of("xX");
  int cols = 0, rows = 0;
  auto parse = [](std::string_view s, int& out) {
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && p == s.data() + s.size();
  };
  if (x == std::string_view::npos || !parse(pattern.substr(0, x), cols) ||
      !parse(pattern.substr(x + 1), rows) || cols < 2 || rows < 2) {
    return make_error("board '" + std::string(pattern) +
                      "': expected COLSxROWS inner corners, e.g. 9x6 (each at least 2)");
  }
  if (!(square_m > 0) || !std::isfinite(square_m)) {
    return make_error("board square size must be positive (metres)");
  }
  return BoardSpec{cols, rows, square_m};
}

std::vector<Eigen::Vector3d> board_points(const BoardSpec& board) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(board.corner_count());
  for (int j = 0; j < board.rows; ++j) {
    for (int i = 0; i < board.cols; ++i)
      points.emplace_back(i * board.square_m, j * board.square_m, 0.0);
  }
  return points;
}

Result<std::vector<Eigen::Vector2d>> detect_corners(const cv::Mat& image, const BoardSpec& board) {
  if (image.empty()) return make_error("empty image");
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 1 && image.depth() == CV_8U) {
    grey = image;
  } else {
    return make_error("corner detection needs an 8-bit grey or colour image");
  }
  std::vector<cv::Point2f> found;
  const cv::Size pattern(board.cols, board.rows);
  bool ok = cv::findChessboardCorners(
      grey, pattern, found,
      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
  if (!ok || found.size() != board.corner_count()) {
    // The sector-based detector finds small, distant or blurred boards the classic one misses.
    found.clear();
    ok = cv::findChessboardCornersSB(
        grey, pattern, found,
        cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
  }
  if (!ok || found.size() != board.corner_count()) {
    return make_error("no " + std::to_string(board.cols) + "x" + std::to_string(board.rows) +
                      " chessboard found");
  }
  // Sub-pixel refinement with OpenCV's sample window (11 px half-size) where the corners are far
  // enough apart, shrunk to 0.6 of the corner spacing where they are not: a window that reaches
  // the neighbouring corners pulls the estimate (seen at 0.9), and on a distant 13x12 board with
  // 10 px squares this refinement halves the sector detector's own error (floor-pose test).
  double spacing = 1e9;
  // Along rows and down columns: non-square pixels (a ToF's) make the two differ.
  const auto pair_spacing = [&](int a_index, int b_index) {
    const auto& a = found[static_cast<std::size_t>(a_index)];
    const auto& b = found[static_cast<std::size_t>(b_index)];
    spacing = std::min(spacing, static_cast<double>(std::hypot(a.x - b.x, a.y - b.y)));
  };
  for (int j = 0; j < board.rows; ++j) {
    for (int i = 0; i < board.cols; ++i) {
      if (i + 1 < board.cols) pair_spacing(j * board.cols + i, j * board.cols + i + 1);
      if (j + 1 < board.rows) pair_spacing(j * board.cols + i, (j + 1) * board.cols + i);
    }
  }
  const int half = std::clamp(static_cast<int>(spacing * 0.6), 2, 11);
  cv::cornerSubPix(grey, found, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 30, 0.0001));
  // Detectors may return the grid rotated by 180 degrees. On a board with an odd number of
  // squares in total per diagonal ((cols + rows) odd) the squares diagonally outside the first
  // and last corners differ in colour; the board frame has its origin at the corner whose
  // outside square is dark, so the order is fixed here.
  if ((board.cols + board.rows) % 2 == 1) {
    auto outside_square = [&](std::size_t corner, std::size_t diagonal) {
      const cv::Point2f c = found[corner], d = found[diagonal];
      const cv::Point2f p = c + 0.5f * (c - d);
      const int x = std::clamp(static_cast<int>(std::lround(p.x)), 1, grey.cols - 2);
      const int y = std::clamp(static_cast<int>(std::lround(p.y)), 1, grey.rows - 2);
      return cv::mean(grey(cv::Rect(x - 1, y - 1, 3, 3)))[0];
    };
    const std::size_t cols = static_cast<std::size_t>(board.cols);
    const std::size_t last = found.size() - 1;
    const double first_outside = outside_square(0, cols + 1);
    const double last_outside = outside_square(last, last - cols - 1);
    if (first_outside > last_outside) std::reverse(found.begin(), found.end());
  }
  std::vector<Eigen::Vector2d> corners;
  corners.reserve(found.size());
  for (const auto& p : found) corners.emplace_back(p.x, p.y);
  return corners;
}

Result<std::vector<Eigen::Vector2d>> detect_corners(const ImageRGB8& image,
                                                    const BoardSpec& board) {
  const cv::Mat rgb(static_cast<int>(image.height), static_cast<int>(image.width), CV_8UC3,
                    const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  return detect_corners(grey, board);
}

bool project(const CameraModel& camera, const Eigen::Vector3d& p, Eigen::Vector2d& pixel) {
  if (!(p.z() > 1e-9)) return false;
  double xd = 0, yd = 0;
  distort_normalized(camera.distortion, p.x() / p.z(), p.y() / p.z(), xd, yd);
  pixel = {camera.fx * xd + camera.cx, camera.fy * yd + camera.cy};
  return true;
}

double reprojection_rms(const CameraModel& camera, const BoardSpec& board, const Pose& T_cam_board,
                        const std::vector<Eigen::Vector2d>& corners) {
  const auto points = board_points(board);
  double sum = 0;
  for (std::size_t i = 0; i < points.size() && i < corners.size(); ++i) {
    Eigen::Vector2d px;
    if (!project(camera, T_cam_board * points[i], px)) return INFINITY;
    sum += (px - corners[i]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(1, corners.size())));
}

Pose pose_from_rvec_tvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Pose pose = Pose::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) pose.linear()(i, j) = r.at<double>(i, j);
    pose.translation()(i) = tvec.at<double>(i);
  }
  return pose;
}

cv::Mat camera_matrix(const CameraModel& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}

cv::Mat distortion_vector(const CameraModel& c) {
  const auto d = c.distortion.as_opencv();
  return cv::Mat(8, 1, CV_64F, const_cast<double*>(d.data())).clone();
}

Result<Pose> board_pose(const CameraModel& camera, const BoardSpec& board,
                        const std::vector<Eigen::Vector2d>& corners) {
  if (corners.size() != board.corner_count()) {
    return make_error("board pose: " + std::to_string(corners.size()) + " corners for a " +
                      std::to_string(board.cols) + "x" + std::to_string(board.rows) + " board");
  }
  std::vector<cv::Point3d> object;
  for (const auto& p : board_points(board)) object.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> image;
  for (const auto& c : corners) image.emplace_back(c.x(), c.y());
  cv::Mat rvec, tvec;
  const cv::Mat k = camera_matrix(camera), d = distortion_vector(camera);
  if (!cv::solvePnP(object, image, k, d, rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
    return make_error("board pose: PnP failed");
  }
  cv::solvePnPRefineLM(object, image, k, d, rvec, tvec);
  const Pose T_cam_board = pose_from_rvec_tvec(rvec, tvec);
  if (!T_cam_board.matrix().allFinite() || T_cam_board.translation().z() <= 0) {
    return make_error("board pose: the solution puts the board behind the camera");
  }
  return T_cam_board;
}

}  // namespace stepmap::calib
