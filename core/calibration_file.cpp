#include "stepmap/core/calibration_file.h"

#include <yaml-cpp/yaml.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {

// What a matrix key must hold: rows x cols exactly, or (vector_max > 0) one row or one column of
// 1..vector_max numbers.
struct MatrixShape {
  int rows = 0, cols = 0;
  int vector_max = 0;
};

std::string describe(const MatrixShape& shape) {
  if (shape.vector_max > 0) return "1xN or Nx1 with 1 <= N <= " + std::to_string(shape.vector_max);
  return std::to_string(shape.rows) + "x" + std::to_string(shape.cols);
}

// An OpenCV matrix (!!opencv-matrix: rows, cols, dt, data), read only after its rows and cols are
// what the key must hold and its data holds rows x cols numbers of one channel: cv::read
// allocates rows x cols before it looks at the data (rows: 100000 asks for gigabytes). OpenCV's
// own errors become one that names the key.
Result<cv::Mat> read_matrix(const cv::FileNode& node, const std::string& key,
                            const MatrixShape& shape) {
  const std::string field = "field '" + key + "'";
  if (!node.isMap()) return make_error(field + " is not an OpenCV matrix (rows, cols, dt, data)");
  const cv::FileNode rows_node = node["rows"], cols_node = node["cols"];
  if (!rows_node.isInt() || !cols_node.isInt()) {
    return make_error(field + ": 'rows' and 'cols' must be integers");
  }
  const int rows = static_cast<int>(rows_node), cols = static_cast<int>(cols_node);
  const bool fits = shape.vector_max > 0 ? rows >= 1 && cols >= 1 && (rows == 1 || cols == 1) &&
                                               rows <= shape.vector_max && cols <= shape.vector_max
                                         : rows == shape.rows && cols == shape.cols;
  if (!fits) {
    return make_error(field + " is " + std::to_string(rows) + "x" + std::to_string(cols) +
                      ", must be " + describe(shape));
  }
  const cv::FileNode dt = node["dt"];
  const std::string type = dt.isString() ? dt.string() : std::string();
  if (type.size() != 1 || std::string("ucwsifd").find(type[0]) == std::string::npos) {
    return make_error(field + ": 'dt' must be one channel of u, c, w, s, i, f or d");
  }
  const cv::FileNode data = node["data"];
  const auto expected = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (!data.isSeq() || data.size() != expected) {
    return make_error(field + ": 'data' must hold " + std::to_string(expected) + " numbers (" +
                      std::to_string(rows) + "x" + std::to_string(cols) + ")");
  }
  cv::Mat m;
  try {
    node >> m;
    m.convertTo(m, CV_64F);
  } catch (const cv::Exception& e) {
    return make_error(field + ": " + e.err);
  }
  if (m.rows != rows || m.cols != cols || m.channels() != 1) {
    return make_error(field + ": not a " + describe(shape) + " matrix");
  }
  return m;
}

// An integer field within lo..hi (OpenCV reads a real or a text as an int unchecked).
Result<int> read_int(const cv::FileNode& node, const std::string& key, int lo, int hi) {
  if (!node.isInt()) return make_error("field '" + key + "' must be an integer");
  const int v = static_cast<int>(node);
  if (v < lo || v > hi) {
    return make_error("field '" + key + "' = " + std::to_string(v) + " (must be " +
                      std::to_string(lo) + ".." + std::to_string(hi) + ")");
  }
  return v;
}

constexpr int kMaxDistortionTerms = 14;  // OpenCV's longest model (k1..k6, p1, p2, s1..s4, tx, ty)
constexpr int kMaxViews = 1 << 20;       // per_view_reprojection_errors

// cv::FileStorage's YAML parser can loop for ever on malformed text (a 73-byte file the fuzzer
// found: `---` run into a key, then lines without a value), so the text must first be YAML to
// yaml-cpp, whose parser is bounded by the text's size. OpenCV's `%YAML:1.0` directive is not
// YAML 1.2 and is left out of that check. A document that is not a mapping is refused too (OpenCV
// reads XML calibration files as well; stepmap reads and writes YAML only).
Status check_yaml_text(const std::string& path, const std::string& text) {
  std::string body = text;
  if (body.rfind("%YAML:", 0) == 0)
    body.erase(0, body.find('\n') == std::string::npos ? body.size() : body.find('\n') + 1);
  try {
    const YAML::Node root = YAML::Load(body);
    if (!root.IsMap()) return make_error(path + ": not a calibration file (no YAML mapping)");
  } catch (const YAML::Exception& e) {
    return make_error(path + ": not a calibration file (YAML, line " +
                      std::to_string(e.mark.line + 1) + "): " + e.msg);
  }
  return ok_status();
}

Result<CameraCalibration> read_calibration_unguarded(const std::string& path) {
  // Checked before OpenCV parses it: a regular text file (NUL bytes hang cv::FileStorage) of at
  // most kMaxCalibrationFileBytes; then cv::FileStorage parses that text from memory.
  auto text = read_text_file(path, kMaxCalibrationFileBytes);
  if (!text) return text.error();
  STEPMAP_TRY(check_yaml_text(path, *text));
  CameraCalibration c;
  cv::FileStorage fs;
  try {
    fs.open(*text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_AUTO);
  } catch (const cv::Exception& e) {
    return make_error(path + ": not a calibration file (OpenCV FileStorage YAML): " + e.err);
  }
  if (!fs.isOpened()) return make_error(path + ": cannot open calibration file");
  auto error = [&](const std::string& what) {
    return make_error(path + ": " + what);
  };
  auto need = [&](const char* key) -> Result<cv::FileNode> {
    cv::FileNode node = fs[key];
    if (node.empty()) return error(std::string("missing field '") + key + "'");
    return node;
  };
  auto need_int = [&](const char* key, int lo, int hi) -> Result<int> {
    auto node = need(key);
    if (!node) return node.error();
    auto v = read_int(*node, key, lo, hi);
    if (!v) return error(v.message());
    return v;
  };
  auto matrix = [&](const char* key, const MatrixShape& shape) -> Result<cv::Mat> {
    auto node = need(key);
    if (!node) return node.error();
    auto m = read_matrix(*node, key, shape);
    if (!m) return error(m.message());
    return m;
  };
  auto optional_int = [&](const char* key, int lo, int hi, int& out) -> Status {
    if (fs[key].empty()) return ok_status();
    auto v = need_int(key, lo, hi);
    if (!v) return v.error();
    out = *v;
    return ok_status();
  };

  auto width = need_int("image_width", 1, std::numeric_limits<int>::max());
  if (!width) return width.error();
  auto height = need_int("image_height", 1, std::numeric_limits<int>::max());
  if (!height) return height.error();
  c.camera.width = static_cast<std::uint32_t>(*width);
  c.camera.height = static_cast<std::uint32_t>(*height);
  auto k = matrix("camera_matrix", {3, 3, 0});
  if (!k) return k.error();
  auto d = matrix("distortion_coefficients", {0, 0, kMaxDistortionTerms});
  if (!d) return d.error();
  c.camera.fx = k->at<double>(0, 0);
  c.camera.fy = k->at<double>(1, 1);
  c.camera.cx = k->at<double>(0, 2);
  c.camera.cy = k->at<double>(1, 2);
  if (std::abs(k->at<double>(0, 1)) > 1e-9) {
    return error("field 'camera_matrix' has a skew term, which is not supported");
  }
  const std::vector<double> coefficients(d->begin<double>(), d->end<double>());
  auto distortion = distortion_from_opencv(coefficients);
  if (!distortion) return error("field 'distortion_coefficients': " + distortion.message());
  c.camera.distortion = *distortion;
  c.distortion_terms = static_cast<int>(coefficients.size());
  if (!fs["avg_reprojection_error"].empty()) fs["avg_reprojection_error"] >> c.rms_px;
  if (!fs["per_view_reprojection_errors"].empty()) {
    auto e = matrix("per_view_reprojection_errors", {0, 0, kMaxViews});
    if (!e) return e.error();
    c.per_view_rms_px.assign(e->begin<double>(), e->end<double>());
  }
  STEPMAP_TRY(optional_int("flags", std::numeric_limits<int>::min(),
                           std::numeric_limits<int>::max(), c.flags));
  if (!fs["calibration_time"].empty()) fs["calibration_time"] >> c.calibration_time;
  if (!fs["offset_mask"].empty()) {
    fs["offset_mask"] >> c.offset_mask;
    if (fs["offset_valid_interval"].empty()) {
      return error("'offset_mask' needs field 'offset_valid_interval' [near, far]");
    }
    auto interval = matrix("offset_valid_interval", {0, 0, 2});
    if (!interval) return interval.error();
    if (interval->total() != 2) return error("field 'offset_valid_interval' needs 2 numbers");
    c.offset_valid_near = interval->at<double>(0);
    c.offset_valid_far = interval->at<double>(1);
    if (!(c.offset_valid_near >= 0 && c.offset_valid_far > c.offset_valid_near)) {
      return error("field 'offset_valid_interval' must be 0 <= near < far");
    }
  }
  if (!fs["depth_scale"].empty()) {
    fs["depth_scale"] >> c.depth_scale;
    if (!(c.depth_scale > 0)) return error("field 'depth_scale' must be positive");
  }
  STEPMAP_TRY(optional_int("board_width", 0, std::numeric_limits<int>::max(), c.board_width));
  STEPMAP_TRY(optional_int("board_height", 0, std::numeric_limits<int>::max(), c.board_height));
  if (!fs["square_size"].empty()) fs["square_size"] >> c.square_size_m;
  if (!fs["T_world_cam"].empty()) {
    auto t = matrix("T_world_cam", {4, 4, 0});
    if (!t) return t.error();
    Pose pose = Pose::Identity();
    for (int r = 0; r < 4; ++r) {
      for (int col = 0; col < 4; ++col) pose.matrix()(r, col) = t->at<double>(r, col);
    }
    if (auto ok = validate_pose(pose, "T_world_cam"); !ok) {
      return error("field 'T_world_cam': " + ok.message());
    }
    c.T_world_cam = pose;
    if (!fs["floor_reprojection_error"].empty()) fs["floor_reprojection_error"] >> c.floor_rms_px;
  }
  if (auto ok = validate(c.camera); !ok) return error(ok.message());
  return c;
}

}  // namespace

Result<CameraCalibration> read_calibration(const std::string& path) {
  // cv::Exception and std::bad_alloc from any field: an error naming the file, never an escape.
  return guard_reader(path, [&] { return read_calibration_unguarded(path); });
}

static Status write_calibration_direct(const std::string& path, const CameraCalibration& c) {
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

Status write_calibration(const std::string& path, const CameraCalibration& c) {
  return write_atomically(
      path, [&](const std::string& temporary) { return write_calibration_direct(temporary, c); });
}

static Status write_ros_camera_info_direct(const std::string& path, const CameraCalibration& c,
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

Status write_ros_camera_info(const std::string& path, const CameraCalibration& c,
                             const std::string& camera_name) {
  return write_atomically(path, [&](const std::string& temporary) {
    return write_ros_camera_info_direct(temporary, c, camera_name);
  });
}

}  // namespace stepmap
