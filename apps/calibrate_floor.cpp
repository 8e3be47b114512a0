// `stepmap calibrate floor`: a fixed camera's pose from a board on the floor.
#include "stepmap/apps/calibrate.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/calib/camera_calibration.h"
#include "stepmap/calib/chessboard.h"
#include "stepmap/core/calibration_file.h"

namespace stepmap::apps {

namespace {

Result<std::vector<double>> parse_numbers(const std::string& text, std::size_t count,
                                          const char* what) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return make_error(std::string(what) + ": '" + item + "' is not a number");
    }
  }
  if (v.size() != count) {
    return make_error(std::string(what) + ": expected " + std::to_string(count) +
                      " comma-separated numbers, got " + std::to_string(v.size()));
  }
  return v;
}

}  // namespace

int run_calibrate_floor(const CalibrateFloorOptions& o) {
  auto board = calib::parse_board(o.board, o.square);
  auto calibration = read_calibration(o.calib);
  auto placement = parse_numbers(o.board_pose, 3, "--board-pose x,y,yaw_deg");
  for (const Status& s : {board.ok() ? ok_status() : Status(board.error()),
                          calibration.ok() ? ok_status() : Status(calibration.error()),
                          placement.ok() ? ok_status() : Status(placement.error())}) {
    if (!s) {
      spdlog::error("{}", s.message());
      return kExitUsage;
    }
  }
  // The board lies face up: its first inner corner at (x, y), its rows of corners heading yaw,
  // its z axis (x cross y) into the floor.
  const double yaw = (*placement)[2] * std::numbers::pi / 180.0;
  Pose T_world_board = Pose::Identity();
  T_world_board.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
                               .toRotationMatrix();
  T_world_board.translation() = Eigen::Vector3d((*placement)[0], (*placement)[1], 0);
  std::vector<calib::FloorBoardView> views;
  for (const std::string& image : o.images) {
    const cv::Mat grey = cv::imread(image, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) {
      spdlog::warn("skipped {}: cannot be read as an image", image);
      continue;
    }
    if (static_cast<std::uint32_t>(grey.cols) != calibration->camera.width ||
        static_cast<std::uint32_t>(grey.rows) != calibration->camera.height) {
      spdlog::warn("skipped {}: {}x{}, the calibration is for {}x{}", image, grey.cols, grey.rows,
                   calibration->camera.width, calibration->camera.height);
      continue;
    }
    auto corners = calib::detect_corners(grey, *board);
    if (!corners) {
      spdlog::warn("skipped {}: {}", image, corners.message());
      continue;
    }
    views.push_back({std::move(*corners), T_world_board});
  }
  if (views.empty()) {
    spdlog::error("calibrate floor: the board was found in none of the images");
    return kExitNotMet;
  }
  auto pose = calib::floor_pose(calibration->camera, *board, views);
  if (!pose) {
    spdlog::error("{}", pose.message());
    return kExitNotMet;
  }
  CameraCalibration out = *calibration;
  out.T_world_cam = pose->T_world_cam;
  out.floor_rms_px = pose->rms_px;
  const Eigen::Vector3d c = pose->T_world_cam.translation();
  std::printf("%zu views; camera centre (%.4f, %.4f, %.4f) m; reprojection %.4f px\n", views.size(),
              c.x(), c.y(), c.z(), pose->rms_px);
  if (auto ok = write_calibration(o.out, out); !ok) {
    spdlog::error("{}", ok.message());
    return kExitEnvironment;
  }
  std::printf("wrote %s\n", o.out.c_str());
  return kExitOk;
}

}  // namespace stepmap::apps
