#include "stepmap/bench/warp_scene.h"

#include <cmath>
#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "stepmap/reference/warp_ground.h"
#include "stepmap/sim/floor_scene.h"

namespace stepmap::bench {

namespace {

CameraModel bench_camera() {
  return CameraModel{
      640, 480, 520, 520, 319.5, 239.5, {-0.28, 0.08, 0.0005, -0.0004, -0.01, 0, 0, 0}};
}

Pose bench_pose() {
  // 1.45 m up, looking 55 degrees below the horizon along +x.
  const double depression = 55.0 * M_PI / 180.0;
  const Eigen::Vector3d eye(0, 0, 1.45);
  const Eigen::Vector3d target(1.45 / std::tan(depression), 0, 0);
  return look_at(eye, target).value();
}

double coverage_of(const CameraModel& cam, const Pose& T, const GridSpec& grid,
                   const ImageRGB8& image) {
  FloorMosaic m = FloorMosaic::blank(grid);
  if (!reference::warp_ground(image, cam, T, 0, m).ok()) return 0.0;
  return static_cast<double>(m.seen_cells()) / grid.cell_count();
}

}  // namespace

WarpScene make_warp_scene(std::uint32_t cells) {
  WarpScene s;
  s.camera = bench_camera();
  s.T_world_cam = bench_pose();
  s.image = sim::render_floor_view(sim::lab_floor_scene(), s.camera, s.T_world_cam, 1);
  // A square centred on where the optical axis meets the floor, 1.4 m on a side: the reference
  // writes all of it (the benchmarks refuse to run below 90 %, so no variant wins by skipping).
  const Eigen::Vector3d axis = s.T_world_cam.linear().col(2);
  const Eigen::Vector3d c = s.T_world_cam.translation();
  const Eigen::Vector3d hit = c + (-c.z() / axis.z()) * axis;
  const double side = 1.4;
  const double res = side / cells;
  s.grid = GridSpec{hit.x() - side / 2, hit.y() - side / 2, res, cells, cells};
  s.coverage = coverage_of(s.camera, s.T_world_cam, s.grid, s.image);
  return s;
}

const WarpScene& cached_warp_scene(std::uint32_t cells) {
  static std::map<std::uint32_t, std::unique_ptr<WarpScene>> cache;
  auto& s = cache[cells];
  if (!s) s = std::make_unique<WarpScene>(make_warp_scene(cells));
  return *s;
}

bool check_warp_scene(benchmark::State& state, const WarpScene& s) {
  if (s.coverage < 0.9) {
    state.SkipWithError(
        ("scene covers only " + std::to_string(s.coverage * 100) + " % of the grid").c_str());
    return false;
  }
  state.counters["coverage"] = s.coverage;
  return true;
}

void set_cell_throughput(benchmark::State& state, const WarpScene& s) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(s.grid.cell_count()));
}

OpenCvWarp make_opencv_warp(const WarpScene& s) {
  OpenCvWarp w;
  const cv::Mat K =
      (cv::Mat_<double>(3, 3) << s.camera.fx, 0, s.camera.cx, 0, s.camera.fy, s.camera.cy, 0, 0, 1);
  const auto dist_v = s.camera.distortion.as_opencv();
  const cv::Mat dist(1, 8, CV_64F, const_cast<double*>(dist_v.data()));
  w.image_size = cv::Size(static_cast<int>(s.camera.width), static_cast<int>(s.camera.height));
  w.grid_size = cv::Size(static_cast<int>(s.grid.width), static_cast<int>(s.grid.height));
  cv::initUndistortRectifyMap(K, dist, cv::Mat(), K, w.image_size, CV_16SC2, w.map1, w.map2);
  // Grid cell (i, j) -> undistorted pixel: K * [r1 r2 t] * (cell -> floor point).
  const Pose T_cam_world = s.T_world_cam.inverse();
  Eigen::Matrix3d cell_to_cam;
  cell_to_cam.col(0) = T_cam_world.linear().col(0) * s.grid.resolution;
  cell_to_cam.col(1) = T_cam_world.linear().col(1) * s.grid.resolution;
  cell_to_cam.col(2) = T_cam_world.linear().col(0) * s.grid.cell_centre_x(0) +
                       T_cam_world.linear().col(1) * s.grid.cell_centre_y(0) +
                       T_cam_world.translation();
  Eigen::Matrix3d k;
  k << s.camera.fx, 0, s.camera.cx, 0, s.camera.fy, s.camera.cy, 0, 0, 1;
  const Eigen::Matrix3d H = k * cell_to_cam;
  w.H = cv::Mat(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) w.H.at<double>(r, c) = H(r, c);
  }
  return w;
}

void OpenCvWarp::run(const cv::Mat& raw, cv::Mat& undistorted, cv::Mat& floor) const {
  cv::remap(raw, undistorted, map1, map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::warpPerspective(undistorted, floor, H, grid_size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT);
}

}  // namespace stepmap::bench
