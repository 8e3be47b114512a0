#pragma once
// Calibration targets rendered through a camera model with exact truth: checkerboards seen from
// chosen poses (paper 001's asymmetric board of 50 mm squares, OpenCV's 9x6 sample board), for
// calibration tests whose answer is known. The plane is rendered analytically (each sub-pixel is
// undistorted to its ray and intersected with the board), so edges are exact up to the
// supersampling, and corner detection error is the detector's own.
#include <cstdint>
#include <vector>

#include "stepmap/core/camera.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"

namespace stepmap::sim {

struct Checkerboard {
  int inner_cols = 9;         // inner corners along the board's x (OpenCV's pattern width)
  int inner_rows = 6;         // inner corners along y
  double square_m = 0.025;    // square edge
  double margin_squares = 1;  // white border around the squares (findChessboardCorners needs it)
};

// Board frame = OpenCV's object-point frame: origin at the first inner corner, x along a row of
// corners, y down the columns, z = x cross y (into the board when its face is seen).
// Inner corner (i, j) is at (i * square, j * square, 0).
Checkerboard paper001_board();  // 14 x 13 squares (13x12 inner corners), 50 mm: one pose on a floor
Checkerboard opencv_sample_board();  // 9x6 inner corners, 25 mm

struct TargetRenderOptions {
  int supersample = 4;       // per axis
  double noise_sigma = 0.0;  // grey levels, Gaussian, deterministic in the seed
  std::uint64_t seed = 1;
  std::uint8_t dark = 25, light = 230, background = 120;  // background: beyond the board's margin
};

// The raw (distorted) image of the board at T_cam_board, grey in all three channels.
ImageRGB8 render_checkerboard(const Checkerboard& board, const CameraModel& camera,
                              const Pose& T_cam_board, const TargetRenderOptions& options = {});

// A time-of-flight sensor's amplitude image of the board (its intrinsics are calibrated on these,
// paper 000 section IV): per sub-pixel, amplitude_at_1m x reflectivity x cos(incidence) / r^2
// (the board's grey level / 255 as reflectivity), averaged over the pixel, with Gaussian noise of
// `noise_fraction` of the amplitude. Row-major from the top row; what the sensor writes as its
// 16-bit amplitude PNG.
struct AmplitudeRenderOptions {
  int supersample = 4;
  double amplitude_at_1m = 20000;
  double noise_fraction = 0.02;
  std::uint64_t seed = 1;
  TargetRenderOptions board;  // grey levels of the squares, border and background
};
std::vector<float> render_checkerboard_amplitude(const Checkerboard& board,
                                                 const CameraModel& camera, const Pose& T_cam_board,
                                                 const AmplitudeRenderOptions& options = {});

// Grey level of the board surface at board-frame (x, y), before noise.
std::uint8_t checkerboard_value(const Checkerboard& board, double x, double y,
                                const TargetRenderOptions& options);

}  // namespace stepmap::sim
