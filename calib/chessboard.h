#pragma once
// Chessboard targets: the board description, its object points, corner detection (OpenCV's
// findChessboardCorners, refined by cornerSubPix) and projection through a camera model.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"

namespace stepmap::calib {

struct BoardSpec {
  int cols = 9;  // inner corners along a row (OpenCV's pattern width)
  int rows = 6;  // inner corners along a column
  double square_m = 0.025;
  std::size_t corner_count() const { return static_cast<std::size_t>(cols) * rows; }
};

// "9x6" (inner corners, as OpenCV counts them) and a square size in metres.
Result<BoardSpec> parse_board(std::string_view pattern, double square_m);

// Corner (i, j) at (i * square, j * square, 0), i fastest: the order findChessboardCorners returns.
std::vector<Eigen::Vector3d> board_points(const BoardSpec& board);

// Detects the inner corners in a grey (CV_8UC1) or colour image, ordered from the corner whose
// diagonally-outside square is dark (unique when cols + rows is odd, as for 9x6 and 13x12
// boards, so the board's pose is unique). An error says the board was not found (the caller
// skips the view).
Result<std::vector<Eigen::Vector2d>> detect_corners(const cv::Mat& image, const BoardSpec& board);
Result<std::vector<Eigen::Vector2d>> detect_corners(const ImageRGB8& image, const BoardSpec& board);

// Pixel of a camera-frame point through the pinhole and distortion model; false behind the camera.
bool project(const CameraModel& camera, const Eigen::Vector3d& p_cam, Eigen::Vector2d& pixel);

// RMS distance [px] between detected corners and the board projected at T_cam_board.
double reprojection_rms(const CameraModel& camera, const BoardSpec& board, const Pose& T_cam_board,
                        const std::vector<Eigen::Vector2d>& corners);

// The board's pose in a calibrated camera from one view: OpenCV's planar PnP (IPPE), then
// Levenberg-Marquardt on the reprojection error.
Result<Pose> board_pose(const CameraModel& camera, const BoardSpec& board,
                        const std::vector<Eigen::Vector2d>& corners);

// The pose OpenCV's (rvec, tvec) pair stands for (Rodrigues rotation vector, translation).
Pose pose_from_rvec_tvec(const cv::Mat& rvec, const cv::Mat& tvec);

// OpenCV matrices of a camera model (K 3x3, distortion 8x1).
cv::Mat camera_matrix(const CameraModel& camera);
cv::Mat distortion_vector(const CameraModel& camera);

}  // namespace stepmap::calib
