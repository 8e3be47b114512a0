#include "bench/warp_scene.h"

#include <cmath>

#include "reference/warp_ground.h"
#include "sim/floor_scene.h"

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

}  // namespace stepmap::bench
