#include "core/calibration_file.h"

#include <opencv2/core.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace stepmap {

Result<CameraCalibration> read_calibration(const std::string& path) {
  CameraCalibration c;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return make_error(path + ": cannot open calibration file");
    auto need = [&](const char* key) -> cv::FileNode {
      cv::FileNode node = fs[key];
      if (node.empty()) throw std::runtime_error(std::string("missing field '") + key + "'");
      return node;
    };
    c.camera.width = static_cast<std::uint32_t>(static_cast<int>(need("image_width")));
    c.camera.height = static_cast<std::uint32_t>(static_cast<int>(need("image_height")));
    cv::Mat k, d;
    need("camera_matrix") >> k;
    need("distortion_coefficients") >> d;
    if (k.rows != 3 || k.cols != 3) {
      return make_error(path + ": field 'camera_matrix' must be 3x3");
    }
    k.convertTo(k, CV_64F);
    d.convertTo(d, CV_64F);
    c.camera.fx = k.at<double>(0, 0);
    c.camera.fy = k.at<double>(1, 1);
    c.camera.cx = k.at<double>(0, 2);
    c.camera.cy = k.at<double>(1, 2);
    if (std::abs(k.at<double>(0, 1)) > 1e-9) {
      return make_error(path + ": field 'camera_matrix' has a skew term, which is not supported");
    }
    const std::vector<double> coefficients(d.begin<double>(), d.end<double>());
    auto distortion = distortion_from_opencv(coefficients);
    if (!distortion) {
      return make_error(path + ": field 'distortion_coefficients': " + distortion.message());
    }
    c.camera.distortion = *distortion;
    c.distortion_terms = static_cast<int>(coefficients.size());
    if (!fs["avg_reprojection_error"].empty()) fs["avg_reprojection_error"] >> c.rms_px;
    if (!fs["per_view_reprojection_errors"].empty()) {
      cv::Mat e;
      fs["per_view_reprojection_errors"] >> e;
      e.convertTo(e, CV_64F);
      c.per_view_rms_px.assign(e.begin<double>(), e.end<double>());
    }
    if (!fs["flags"].empty()) fs["flags"] >> c.flags;
    if (!fs["calibration_time"].empty()) fs["calibration_time"] >> c.calibration_time;
    if (!fs["offset_mask"].empty()) {
      fs["offset_mask"] >> c.offset_mask;
      cv::Mat interval;
      if (fs["offset_valid_interval"].empty()) {
        return make_error(path + ": 'offset_mask' needs field 'offset_valid_interval' [near, far]");
      }
      fs["offset_valid_interval"] >> interval;
      interval.convertTo(interval, CV_64F);
      if (interval.total() != 2)
        return make_error(path + ": field 'offset_valid_interval' needs 2 numbers");
      c.offset_valid_near = interval.at<double>(0);
      c.offset_valid_far = interval.at<double>(1);
      if (!(c.offset_valid_near >= 0 && c.offset_valid_far > c.offset_valid_near)) {
        return make_error(path + ": field 'offset_valid_interval' must be 0 <= near < far");
      }
    }
    if (!fs["depth_scale"].empty()) {
      fs["depth_scale"] >> c.depth_scale;
      if (!(c.depth_scale > 0)) return make_error(path + ": field 'depth_scale' must be positive");
    }
    if (!fs["board_width"].empty()) fs["board_width"] >> c.board_width;
    if (!fs["board_height"].empty()) fs["board_height"] >> c.board_height;
    if (!fs["square_size"].empty()) fs["square_size"] >> c.square_size_m;
    if (!fs["T_world_cam"].empty()) {
      cv::Mat t;
      fs["T_world_cam"] >> t;
      if (t.rows != 4 || t.cols != 4) return make_error(path + ": field 'T_world_cam' must be 4x4");
      t.convertTo(t, CV_64F);
      Pose pose = Pose::Identity();
      for (int r = 0; r < 4; ++r) {
        for (int col = 0; col < 4; ++col) pose.matrix()(r, col) = t.at<double>(r, col);
      }
      if (auto ok = validate_pose(pose, "T_world_cam"); !ok) {
        return make_error(path + ": field 'T_world_cam': " + ok.message());
      }
      c.T_world_cam = pose;
      if (!fs["floor_reprojection_error"].empty()) fs["floor_reprojection_error"] >> c.floor_rms_px;
    }
  } catch (const std::exception& e) {
    return make_error(path + ": " + e.what());
  }
  if (auto ok = validate(c.camera); !ok) return make_error(path + ": " + ok.message());
  return c;
}

Status write_calibration(const std::string& path, const CameraCalibration& c) {
  STEPMAP_TRY(validate(c.camera));
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return make_error(path + ": cannot write");
    if (!c.calibration_time.empty()) fs << "calibration_time" << c.calibration_time;
    if (!c.per_view_rms_px.empty()) fs << "nframes" << static_cast<int>(c.per_view_rms_px.size());
    fs << "image_width" << static_cast<int>(c.camera.width);
    fs << "image_height" << static_cast<int>(c.camera.height);
    if (c.board_width > 0) {
      fs << "board_width" << c.board_width << "board_height" << c.board_height;
      fs << "square_size" << c.square_size_m;
    }
    fs << "flags" << c.flags;
    const cv::Mat k = (cv::Mat_<double>(3, 3) << c.camera.fx, 0, c.camera.cx, 0, c.camera.fy,
                       c.camera.cy, 0, 0, 1);
    fs << "camera_matrix" << k;
    const auto all = c.camera.distortion.as_opencv();
    const int terms = c.distortion_terms == 4 || c.distortion_terms == 8 ? c.distortion_terms : 5;
    for (int i = terms; i < 8; ++i) {
      if (all[static_cast<std::size_t>(i)] != 0) {
        return make_error(path + ": distortion has terms beyond the " + std::to_string(terms) +
                          " to be written");
      }
    }
    fs << "distortion_coefficients"
       << cv::Mat(terms, 1, CV_64F, const_cast<double*>(all.data())).clone();
    fs << "avg_reprojection_error" << c.rms_px;
    if (c.depth_scale > 0) fs << "depth_scale" << c.depth_scale;
    if (!c.offset_mask.empty()) {
      fs << "offset_mask" << c.offset_mask;
      fs << "offset_valid_interval"
         << (cv::Mat_<double>(2, 1) << c.offset_valid_near, c.offset_valid_far);
    }
    if (!c.per_view_rms_px.empty()) {
      fs << "per_view_reprojection_errors" << cv::Mat(c.per_view_rms_px, true);
    }
    if (c.T_world_cam) {
      cv::Mat t(4, 4, CV_64F);
      for (int r = 0; r < 4; ++r) {
        for (int col = 0; col < 4; ++col) t.at<double>(r, col) = c.T_world_cam->matrix()(r, col);
      }
      fs << "T_world_cam" << t;
      fs << "floor_reprojection_error" << c.floor_rms_px;
    }
  } catch (const std::exception& e) {
    return make_error(path + ": " + e.what());
  }
  return ok_status();
}

Status write_ros_camera_info(const std::string& path, const CameraCalibration& c,
                             const std::string& camera_name) {
  STEPMAP_TRY(validate(c.camera));
  const auto d = c.camera.distortion.as_opencv();
  const bool rational = d[5] != 0 || d[6] != 0 || d[7] != 0 || c.distortion_terms == 8;
  std::ostringstream s;
  s.precision(12);
  const CameraModel& m = c.camera;
  s << "image_width: " << m.width << "\nimage_height: " << m.height
    << "\ncamera_name: " << camera_name << "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: ["
    << m.fx << ", 0, " << m.cx << ", 0, " << m.fy << ", " << m.cy << ", 0, 0, 1]\n"
    << "distortion_model: " << (rational ? "rational_polynomial" : "plumb_bob")
    << "\ndistortion_coefficients:\n  rows: 1\n  cols: " << (rational ? 8 : 5) << "\n  data: [";
  for (int i = 0; i < (rational ? 8 : 5); ++i)
    s << (i ? ", " : "") << d[static_cast<std::size_t>(i)];
  s << "]\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
    << "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [" << m.fx << ", 0, " << m.cx
    << ", 0, 0, " << m.fy << ", " << m.cy << ", 0, 0, 0, 1, 0]\n";
  std::ofstream out(path);
  if (!out) return make_error(path + ": cannot write");
  out << s.str();
  return out ? ok_status() : Status(make_error(path + ": write failed"));
}

}  // namespace stepmap
