#pragma once
// Intrinsic calibration by Zhang's method through OpenCV (calibrateCamera) from chessboard views;
// a fixed camera's floor pose from a board lying on the floor (paper 001, eqs. 1-2); and the
// marker-body-to-camera transform by hand-eye calibration (OpenCV's calibrateHandEye), refined
// by minimising the reprojection error over all views.
#include <filesystem>
#include <string>
#include <vector>

#include "stepmap/calib/chessboard.h"
#include "stepmap/core/calibration_file.h"

namespace stepmap::calib {

struct BoardView {
  std::string name;  // for reports (file name)
  std::vector<Eigen::Vector2d> corners;
};

struct IntrinsicsOptions {
  bool fix_aspect = false;    // CALIB_FIX_ASPECT_RATIO at fx = fy (OpenCV's sample, flags 2)
  bool rational = false;      // 8 coefficients (CALIB_RATIONAL_MODEL)
  bool zero_tangent = false;  // CALIB_ZERO_TANGENT_DIST
  std::size_t min_views = 3;  // fewer found boards is an error
};

struct IntrinsicsResult {
  CameraCalibration calibration;
  std::vector<Pose> T_cam_board;  // one per used view
  std::vector<std::string> used_views;
  std::vector<std::string> skipped_views;  // "name: reason"
};

Result<IntrinsicsResult> calibrate_intrinsics(const std::vector<BoardView>& views,
                                              std::uint32_t width, std::uint32_t height,
                                              const BoardSpec& board,
                                              const IntrinsicsOptions& options = {});

// A 16-bit amplitude image (a time-of-flight sensor's, whose values span a few hundred to tens of
// thousands with range) as 8-bit grey for the corner detector: stretched linearly between the 1st
// and 99th percentiles of its non-zero pixels.
cv::Mat amplitude_to_grey(const cv::Mat& amplitude);
// An image for calibration: 8-bit as grey, 16-bit (ToF amplitude) stretched as above; empty when
// it cannot be read.
cv::Mat read_calibration_image(const std::string& path);

// The .png/.jpg/.jpeg/.bmp/.tif(f) files of a folder, in name order. An error, naming the folder,
// when it is not one, holds none, or none of them can be read as an image: the input is bad,
// not the calibration.
Result<std::vector<std::filesystem::path>> calibration_images(const std::string& folder);

// Every .png/.jpg/.jpeg/.bmp/.tif(f) in a folder, in name order, colour, grey or 16-bit ToF
// amplitude images alike; views where the board is not found are reported in skipped_views.
Result<IntrinsicsResult> calibrate_intrinsics_from_folder(const std::string& folder,
                                                          const BoardSpec& board,
                                                          const IntrinsicsOptions& options = {});

struct FloorPose {
  Pose T_world_cam = Pose::Identity();
  double rms_px = 0;
};

// A board seen by the fixed camera, lying on the floor at T_world_board.
struct FloorBoardView {
  std::vector<Eigen::Vector2d> corners;
  Pose T_world_board = Pose::Identity();
};

// A fixed camera's pose from views of a board on the floor (paper 001, eqs. 1-2: the plane-to-
// image homography of a known board gives K [r1 r2 t]); here PnP on the first view, then one
// Levenberg-Marquardt fit of T_world_cam to every view's corners. Several frames of one
// placement average the pixel noise; several placements also spread the constraint.
Result<FloorPose> floor_pose(const CameraModel& camera, const BoardSpec& board,
                             const std::vector<FloorBoardView>& views);

// One view for hand-eye calibration: the mocap body's pose and the board seen by its camera at
// the same instant.
struct HandEyeView {
  Pose T_world_body = Pose::Identity();
  std::vector<Eigen::Vector2d> corners;
  // Optional: the body's markers as the mocap saw them at this instant (world frame, NaN where
  // unseen), in the order of HandEyeOptions::markers_in_body. With them the refinement is the
  // joint maximum-likelihood fit below instead of treating the body poses as exact.
  std::vector<Eigen::Vector3d> markers_world;
};

struct HandEyeOptions {
  std::vector<Eigen::Vector3d> markers_in_body;  // the body's marker model (for markers_world)
};

struct HandEyeResult {
  Pose T_body_cam = Pose::Identity();
  Pose T_world_board = Pose::Identity();
  double initial_rms_px = 0;  // after calibrateHandEye, before refinement
  double rms_px = 0;          // after refinement
  double marker_rms_m = 0;    // marker residual of the joint fit (0 without marker data)
  bool joint_fit = false;     // whether the marker-level joint fit ran
  std::size_t views = 0;
};

// Needs at least three views whose relative motions rotate about at least two distinct axes
// (otherwise the transform is not determined); refuses such sets with the reason.
//
// Stages: per-view board poses by PnP; OpenCV's calibrateHandEye (Park) for a start; then
// Levenberg-Marquardt over (T_body_cam, T_world_board) on the reprojection error with the body
// poses held fixed. When every view carries its markers, a last fit also frees each view's
// camera pose and weighs the two kinds of evidence by their own noise (pixel and marker RMS,
// measured from the data): corners constrain the camera poses, markers the body poses, so mocap
// noise is no longer pushed into the image residual, where rotation about the optical axis is
// weakly observed.
Result<HandEyeResult> calibrate_hand_eye(const CameraModel& camera, const BoardSpec& board,
                                         const std::vector<HandEyeView>& views,
                                         const HandEyeOptions& options = {});

}  // namespace stepmap::calib
