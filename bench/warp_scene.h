#pragma once
// The warp benchmarks' input: a 640x480 head camera with barrel distortion over the lab floor, and
// a square floor grid that it sees at least 90 % of (checked, not assumed).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <opencv2/core.hpp>

#include "stepmap/core/camera.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image.h"
#include "stepmap/core/pose.h"

namespace stepmap::bench {

struct WarpScene {
  CameraModel camera;
  Pose T_world_cam;
  GridSpec grid;
  ImageRGB8 image;
  double coverage = 0.0;  // fraction of grid cells the reference writes
};

// `cells` per side; the grid's extent is fixed (it depends only on the view), so every size warps
// the same floor at a different resolution.
WarpScene make_warp_scene(std::uint32_t cells);

// The scene of each size, made once per process (the warp and camera-path benchmarks share it).
const WarpScene& cached_warp_scene(std::uint32_t cells);

// Refuses (SkipWithError) a scene that sees under 90 % of its grid, so no variant wins by
// skipping work; records the coverage otherwise.
bool check_warp_scene(benchmark::State& state, const WarpScene& s);

// items_per_second = grid cells per second.
void set_cell_throughput(benchmark::State& state, const WarpScene& s);

// The OpenCV chain a user writes for a distorted camera, set up for a scene: undistortion maps
// once (cv::initUndistortRectifyMap), then per frame cv::remap and cv::warpPerspective of the
// undistorted image onto the grid through the floor homography (grid cell -> undistorted pixel).
struct OpenCvWarp {
  cv::Mat map1, map2;  // for cv::remap
  cv::Mat H;           // 3x3, for cv::warpPerspective with WARP_INVERSE_MAP
  cv::Size image_size, grid_size;
  // Warps `raw` (the scene's RGB8 image) onto the grid; `undistorted` is scratch.
  void run(const cv::Mat& raw, cv::Mat& undistorted, cv::Mat& floor) const;
};
OpenCvWarp make_opencv_warp(const WarpScene& s);

}  // namespace stepmap::bench
