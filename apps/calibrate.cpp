// `stepmap calibrate camera`: Zhang's method over chessboard images.
#include "stepmap/apps/calibrate.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/calib/camera_calibration.h"
#include "stepmap/calib/chessboard.h"
#include "stepmap/core/calibration_file.h"

namespace stepmap::apps {

namespace {

void print_camera(const CameraCalibration& c) {
  const CameraModel& m = c.camera;
  std::printf("image %ux%u  fx %.4f  fy %.4f  cx %.4f  cy %.4f\n", m.width, m.height, m.fx, m.fy,
              m.cx, m.cy);
  const auto d = m.distortion.as_opencv();
  std::printf("distortion k1 %.6f k2 %.6f p1 %.6f p2 %.6f k3 %.6f", d[0], d[1], d[2], d[3], d[4]);
  if (c.distortion_terms == 8) std::printf(" k4 %.6f k5 %.6f k6 %.6f", d[5], d[6], d[7]);
  std::printf("\nRMS reprojection error %.4f px\n", c.rms_px);
}

}  // namespace

int run_calibrate_camera(const CalibrateCameraOptions& o) {
  auto board = calib::parse_board(o.board, o.square);
  if (!board) {
    spdlog::error("{}", board.message());
    return kExitUsage;
  }
  if (auto images = calib::calibration_images(o.images); !images) {
    spdlog::error("calibrate camera: --images {}", images.message());
    return kExitUsage;
  }
  calib::IntrinsicsOptions options;
  options.fix_aspect = o.fix_aspect;
  options.rational = o.rational;
  options.zero_tangent = o.zero_tangent;
  auto run = calib::calibrate_intrinsics_from_folder(o.images, *board, options);
  if (!run) {
    spdlog::error("{}", run.message());
    return kExitNotMet;
  }
  for (const auto& s : run->skipped_views) spdlog::warn("skipped {}", s);
  std::printf("%zu views used\n", run->used_views.size());
  for (std::size_t i = 0; i < run->used_views.size(); ++i) {
    std::printf("  %-24s %.4f px\n", run->used_views[i].c_str(),
                run->calibration.per_view_rms_px[i]);
  }
  print_camera(run->calibration);
  if (auto ok = write_calibration(o.out, run->calibration); !ok) {
    spdlog::error("{}", ok.message());
    return kExitEnvironment;
  }
  std::printf("wrote %s\n", o.out.c_str());
  if (!o.ros_yaml.empty()) {
    const std::string name = std::filesystem::path(o.out).stem().string();
    if (auto ok = write_ros_camera_info(o.ros_yaml, run->calibration, name); !ok) {
      spdlog::error("{}", ok.message());
      return kExitEnvironment;
    }
    std::printf("wrote %s\n", o.ros_yaml.c_str());
  }
  return kExitOk;
}

}  // namespace stepmap::apps
