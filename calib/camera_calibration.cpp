#include "stepmap/calib/camera_calibration.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

namespace stepmap::calib {

namespace {

std::vector<cv::Point3f> object_points_cv(const BoardSpec& board) {
  std::vector<cv::Point3f> out;
  for (const auto& p : board_points(board)) {
    out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.0f);
  }
  return out;
}

// Rotation vector (axis * angle) and its inverse, for the refinement's local parametrisation.
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Pose perturb(const Pose& pose, const Eigen::Matrix<double, 6, 1>& delta) {
  Pose out = Pose::Identity();
  out.linear() = exp_so3(delta.head<3>()) * pose.linear();
  out.translation() = pose.translation() + delta.tail<3>();
  return out;
}

// Levenberg-Marquardt over a few poses (6 parameters each: a rotation vector applied on the left
// and a translation), with central-difference Jacobians: the problems here have at most a dozen
// parameters and a few thousand residuals. Returns the final sum of squared residuals.
template <class Residuals>
double refine_poses(std::vector<Pose>& poses, std::size_t residual_count, Residuals&& residuals) {
  const auto n = static_cast<Eigen::Index>(6 * poses.size());
  auto apply = [&](const Eigen::VectorXd& delta, std::vector<Pose>& out) {
    for (std::size_t k = 0; k < poses.size(); ++k) {
      out[k] = perturb(poses[k], delta.segment<6>(static_cast<Eigen::Index>(6 * k)));
    }
  };
  Eigen::VectorXd r(static_cast<Eigen::Index>(residual_count));
  residuals(poses, r);
  double cost = r.squaredNorm(), lambda = 1e-3;
  std::vector<Pose> trial = poses;
  Eigen::VectorXd plus(r.size()), minus(r.size()), r_new(r.size());
  for (int iteration = 0; iteration < 50; ++iteration) {
    Eigen::MatrixXd J(r.size(), n);
    for (Eigen::Index p = 0; p < n; ++p) {
      const double h = 1e-7;  // radians or metres: poses are O(1), so 1e-7 is a relative step
      Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
      delta(p) = h;
      apply(delta, trial);
      residuals(trial, plus);
      delta(p) = -h;
      apply(delta, trial);
      residuals(trial, minus);
      J.col(p) = (plus - minus) / (2 * h);
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd Jtr = J.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() *= (1.0 + lambda);
      const Eigen::VectorXd step = A.ldlt().solve(-Jtr);
      apply(step, trial);
      residuals(trial, r_new);
      if (r_new.squaredNorm() < cost) {
        const double gain = (cost - r_new.squaredNorm()) / cost;
        poses = trial;
        r = r_new;
        cost = r.squaredNorm();
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        if (gain < 1e-12) return cost;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return cost;
}

}  // namespace

Result<IntrinsicsResult> calibrate_intrinsics(const std::vector<BoardView>& views,
                                              std::uint32_t width, std::uint32_t height,
                                              const BoardSpec& board,
                                              const IntrinsicsOptions& options) {
  IntrinsicsResult result;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const BoardView& v : views) {
    if (v.corners.size() != board.corner_count()) {
      result.skipped_views.push_back(v.name + ": " + std::to_string(v.corners.size()) +
                                     " corners, the board has " +
                                     std::to_string(board.corner_count()));
      continue;
    }
    object.push_back(object_points_cv(board));
    std::vector<cv::Point2f> pts;
    for (const auto& c : v.corners)
      pts.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
    image.push_back(std::move(pts));
    result.used_views.push_back(v.name);
  }
  if (image.size() < std::max<std::size_t>(options.min_views, 1)) {
    return make_error("camera calibration: the board was found in " + std::to_string(image.size()) +
                      " views; at least " + std::to_string(options.min_views) + " are needed");
  }
  int flags = 0;
  if (options.fix_aspect) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (options.rational) flags |= cv::CALIB_RATIONAL_MODEL;
  if (options.zero_tangent) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F), d;  // fx/fy ratio 1 for CALIB_FIX_ASPECT_RATIO
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_intrinsics, std_extrinsics, per_view;
  double rms = 0;
  try {
    rms = cv::calibrateCamera(object, image,
                              cv::Size(static_cast<int>(width), static_cast<int>(height)), k, d,
                              rvecs, tvecs, std_intrinsics, std_extrinsics, per_view, flags);
  } catch (const cv::Exception& e) {
    return make_error(std::string("camera calibration: OpenCV: ") + e.what());
  }
  CameraCalibration& c = result.calibration;
  c.camera.width = width;
  c.camera.height = height;
  c.camera.fx = k.at<double>(0, 0);
  c.camera.fy = k.at<double>(1, 1);
  c.camera.cx = k.at<double>(0, 2);
  c.camera.cy = k.at<double>(1, 2);
  const std::vector<double> coefficients(d.begin<double>(), d.end<double>());
  auto distortion = distortion_from_opencv(coefficients);
  if (!distortion) return make_error("camera calibration: " + distortion.message());
  c.camera.distortion = *distortion;
  c.distortion_terms = options.rational ? 8 : 5;
  // OpenCV's returned RMS is over all points; avg_reprojection_error in its sample is the same.
  c.rms_px = rms;
  c.per_view_rms_px.assign(per_view.begin<double>(), per_view.end<double>());
  c.flags = flags;
  {
    const std::time_t now = std::time(nullptr);
    char stamp[64];
    std::strftime(stamp, sizeof stamp, "%c", std::localtime(&now));
    c.calibration_time = stamp;
  }
  c.board_width = board.cols;
  c.board_height = board.rows;
  c.square_size_m = board.square_m;
  for (std::size_t i = 0; i < rvecs.size(); ++i)
    result.T_cam_board.push_back(pose_from_rvec_tvec(rvecs[i], tvecs[i]));
  if (auto ok = validate(c.camera); !ok) return make_error("camera calibration: " + ok.message());
  return result;
}

cv::Mat amplitude_to_grey(const cv::Mat& amplitude) {
  CV_Assert(amplitude.type() == CV_16UC1);
  // A plain linear stretch. Dividing out the range fall-off (the image over its own blur) was
  // tried: at every blur scale it moved the principal point more than it helped (0.4 px plain,
  // 0.6-1.4 px flattened, on the SR-2 test below), so the corner fit sees the raw gradient.
  std::vector<std::uint16_t> values;
  values.reserve(amplitude.total());
  for (int r = 0; r < amplitude.rows; ++r) {
    for (int c = 0; c < amplitude.cols; ++c) {
      const std::uint16_t a = amplitude.at<std::uint16_t>(r, c);
      if (a > 0) values.push_back(a);
    }
  }
  cv::Mat grey(amplitude.rows, amplitude.cols, CV_8UC1, cv::Scalar(0));
  if (values.size() < 2) return grey;
  std::sort(values.begin(), values.end());
  const double lo = values[values.size() / 100], hi = values[values.size() * 99 / 100];
  const double scale = hi > lo ? 255.0 / (hi - lo) : 0.0;
  amplitude.convertTo(grey, CV_8UC1, scale, -lo * scale);
  return grey;
}

cv::Mat read_calibration_image(const std::string& path) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (image.empty()) return image;
  if (image.type() == CV_16UC1) return amplitude_to_grey(image);
  if (image.type() == CV_8UC1) return image;
  return cv::imread(path, cv::IMREAD_GRAYSCALE);
}

Result<std::vector<std::filesystem::path>> calibration_images(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return make_error(folder + ": not a folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return std::tolower(ch); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
        ext == ".tiff") {
      files.push_back(entry.path());
    }
  }
  if (ec) return make_error(folder + ": " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) return make_error(folder + ": no images (.png, .jpg, .bmp, .tif)");
  for (const fs::path& file : files) {
    if (!read_calibration_image(file.string()).empty()) return files;
  }
  return make_error(folder + ": none of its " + std::to_string(files.size()) +
                    " images can be read (" + files.front().filename().string() + ", ...)");
}

Result<IntrinsicsResult> calibrate_intrinsics_from_folder(const std::string& folder,
                                                          const BoardSpec& board,
                                                          const IntrinsicsOptions& options) {
  namespace fs = std::filesystem;
  auto listed = calibration_images(folder);
  if (!listed) return listed.error();
  const std::vector<fs::path>& files = *listed;
  std::vector<BoardView> views;
  std::vector<std::string> skipped;
  int width = 0, height = 0;
  for (const auto& file : files) {
    const cv::Mat grey = read_calibration_image(file.string());
    const std::string name = file.filename().string();
    if (grey.empty()) {
      skipped.push_back(name + ": cannot be read as an image");
      continue;
    }
    if (width == 0) {
      width = grey.cols;
      height = grey.rows;
    } else if (grey.cols != width || grey.rows != height) {
      skipped.push_back(name + ": " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                        ", the other views are " + std::to_string(width) + "x" +
                        std::to_string(height));
      continue;
    }
    auto corners = detect_corners(grey, board);
    if (!corners) {
      skipped.push_back(name + ": " + corners.message());
      continue;
    }
    views.push_back({name, std::move(*corners)});
  }
  auto result = calibrate_intrinsics(views, static_cast<std::uint32_t>(width),
                                     static_cast<std::uint32_t>(height), board, options);
  if (!result) {
    std::string why = result.message();
    for (const auto& s : skipped) why += "\n  skipped " + s;
    return make_error(folder + ": " + why);
  }
  result->skipped_views.insert(result->skipped_views.begin(), skipped.begin(), skipped.end());
  return result;
}

Result<FloorPose> floor_pose(const CameraModel& camera, const BoardSpec& board,
                             const std::vector<FloorBoardView>& views) {
  STEPMAP_TRY(validate(camera));
  if (views.empty()) return make_error("floor pose: no board views");
  for (const FloorBoardView& v : views) {
    STEPMAP_TRY(validate_pose(v.T_world_board, "floor pose: T_world_board"));
    if (v.corners.size() != board.corner_count()) {
      return make_error("floor pose: a view has " + std::to_string(v.corners.size()) +
                        " corners for a " + std::to_string(board.cols) + "x" +
                        std::to_string(board.rows) + " board");
    }
  }
  auto T_cam_board = board_pose(camera, board, views[0].corners);
  if (!T_cam_board) return make_error("floor pose: " + T_cam_board.message());
  // Every view (frames of one placement, or several known placements) constrains the one camera
  // pose; a single distant board leaves tilt and shift nearly interchangeable, so more views
  // help directly.
  const auto points = board_points(board);
  const std::size_t residual_count = views.size() * points.size() * 2;
  auto residuals = [&](const std::vector<Pose>& p, Eigen::VectorXd& r) {
    const Pose T_cam_world = p[0].inverse();
    Eigen::Index k = 0;
    for (const FloorBoardView& v : views) {
      const Pose T_cam_board_v = T_cam_world * v.T_world_board;
      for (std::size_t j = 0; j < points.size(); ++j) {
        Eigen::Vector2d px;
        if (!project(camera, T_cam_board_v * points[j], px)) px = {1e6, 1e6};
        r(k++) = px.x() - v.corners[j].x();
        r(k++) = px.y() - v.corners[j].y();
      }
    }
  };
  std::vector<Pose> unknowns{views[0].T_world_board * T_cam_board->inverse()};
  const double cost = refine_poses(unknowns, residual_count, residuals);
  FloorPose out;
  out.T_world_cam = unknowns[0];
  out.rms_px = std::sqrt(cost / (static_cast<double>(residual_count) / 2));
  return out;
}

Result<HandEyeResult> calibrate_hand_eye(const CameraModel& camera, const BoardSpec& board,
                                         const std::vector<HandEyeView>& views,
                                         const HandEyeOptions& options) {
  STEPMAP_TRY(validate(camera));
  if (views.size() < 3) {
    return make_error("hand-eye: " + std::to_string(views.size()) +
                      " views; at least 3 are needed");
  }
  std::vector<Pose> T_cam_board;
  std::vector<cv::Mat> R_body, t_body, R_board, t_board;
  for (std::size_t i = 0; i < views.size(); ++i) {
    STEPMAP_TRY(validate_pose(views[i].T_world_body, "hand-eye: T_world_body"));
    auto pose = board_pose(camera, board, views[i].corners);
    if (!pose) return make_error("hand-eye: view " + std::to_string(i) + ": " + pose.message());
    T_cam_board.push_back(*pose);
    auto to_cv = [](const Pose& p, std::vector<cv::Mat>& R, std::vector<cv::Mat>& t) {
      cv::Mat r(3, 3, CV_64F), tv(3, 1, CV_64F);
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) r.at<double>(a, b) = p.linear()(a, b);
        tv.at<double>(a) = p.translation()(a);
      }
      R.push_back(r);
      t.push_back(tv);
    };
    to_cv(views[i].T_world_body, R_body, t_body);
    to_cv(*pose, R_board, t_board);
  }
  // Degeneracy: relative body rotations must turn about at least two distinct axes.
  {
    std::vector<Eigen::Vector3d> axes;
    for (std::size_t i = 1; i < views.size(); ++i) {
      const Eigen::AngleAxisd rel(views[0].T_world_body.linear().transpose() *
                                  views[i].T_world_body.linear());
      if (rel.angle() > 2.0 * std::numbers::pi / 180.0) axes.push_back(rel.axis());
    }
    double widest = 0;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      for (std::size_t b = a + 1; b < axes.size(); ++b) {
        widest = std::max(widest, std::acos(std::min(1.0, std::abs(axes[a].dot(axes[b])))));
      }
    }
    if (axes.size() < 2 || widest < 5.0 * std::numbers::pi / 180.0) {
      return make_error(
          "hand-eye: the views rotate about one axis only (or hardly at all); "
          "tilt the sensor about at least two different axes between views");
    }
  }
  cv::Mat R_cam2body, t_cam2body;
  try {
    cv::calibrateHandEye(R_body, t_body, R_board, t_board, R_cam2body, t_cam2body,
                         cv::CALIB_HAND_EYE_PARK);
  } catch (const cv::Exception& e) {
    return make_error(std::string("hand-eye: OpenCV: ") + e.what());
  }
  Pose T_body_cam = Pose::Identity();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) T_body_cam.linear()(a, b) = R_cam2body.at<double>(a, b);
    T_body_cam.translation()(a) = t_cam2body.at<double>(a);
  }
  // The board's world pose: the chordal mean over the views' estimates.
  Eigen::Matrix3d rotation_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d translation_sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Pose estimate = views[i].T_world_body * T_body_cam * T_cam_board[i];
    rotation_sum += estimate.linear();
    translation_sum += estimate.translation();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation_sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  Pose T_world_board = Pose::Identity();
  T_world_board.linear() = svd.matrixU() * fix * svd.matrixV().transpose();
  T_world_board.translation() = translation_sum / static_cast<double>(views.size());

  // Refinement: Levenberg-Marquardt over (T_body_cam, T_world_board), 12 parameters, on the
  // reprojection error of every corner in every view; the mocap poses are held fixed.
  const auto points = board_points(board);
  const std::size_t residual_count = views.size() * points.size() * 2;
  auto residuals = [&](const std::vector<Pose>& p, Eigen::VectorXd& r) {
    Eigen::Index k = 0;
    for (std::size_t i = 0; i < views.size(); ++i) {
      const Pose T_cam_board_i = (views[i].T_world_body * p[0]).inverse() * p[1];
      for (std::size_t j = 0; j < points.size(); ++j) {
        Eigen::Vector2d px;
        if (!project(camera, T_cam_board_i * points[j], px)) px = {1e6, 1e6};
        r(k++) = px.x() - views[i].corners[j].x();
        r(k++) = px.y() - views[i].corners[j].y();
      }
    }
  };
  std::vector<Pose> unknowns{T_body_cam, T_world_board};
  HandEyeResult out;
  {
    Eigen::VectorXd r(static_cast<Eigen::Index>(residual_count));
    residuals(unknowns, r);
    out.initial_rms_px = std::sqrt(r.squaredNorm() / (static_cast<double>(residual_count) / 2));
  }
  const double cost = refine_poses(unknowns, residual_count, residuals);
  T_body_cam = unknowns[0];
  T_world_board = unknowns[1];
  out.T_body_cam = T_body_cam;
  out.T_world_board = T_world_board;
  out.rms_px = std::sqrt(cost / (static_cast<double>(residual_count) / 2));
  out.views = views.size();

  const bool have_markers = !options.markers_in_body.empty() &&
                            std::all_of(views.begin(), views.end(), [&](const HandEyeView& v) {
                              return v.markers_world.size() == options.markers_in_body.size();
                            });
  if (!have_markers) return out;

  // Joint fit: unknowns T_body_cam (X), T_world_board (W) and every view's T_world_cam (C_i).
  // Residuals: corners through C_i^-1 W (weight 1 / sigma_px) and markers C_i X^-1 m vs seen
  // (weight 1 / sigma_marker). The noise levels come from the data: sigma_px from the per-view
  // PnP fits, sigma_marker from rigid fits of the markers to the body poses given.
  double px_sum = 0, marker_sum = 0;
  std::size_t marker_count = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const double rms = reprojection_rms(camera, board, T_cam_board[i], views[i].corners);
    px_sum += rms * rms;
    for (std::size_t m = 0; m < options.markers_in_body.size(); ++m) {
      const Eigen::Vector3d& seen = views[i].markers_world[m];
      if (!seen.allFinite()) continue;
      marker_sum += (views[i].T_world_body * options.markers_in_body[m] - seen).squaredNorm();
      ++marker_count;
    }
  }
  // A rigid fit of k markers leaves 3k - 6 degrees of freedom in 3k coordinates (and PnP 2n - 6
  // in 2n): scale the residuals up to the noise they came from.
  const double corners_n = static_cast<double>(points.size());
  const double sigma_px = std::max(
      std::sqrt(px_sum / static_cast<double>(views.size()) * (2 * corners_n) / (2 * corners_n - 6)),
      0.02);
  const double k = static_cast<double>(options.markers_in_body.size());
  const double sigma_marker =
      std::max(std::sqrt(marker_sum / std::max<std::size_t>(marker_count, 1) / 3.0 * (3 * k) /
                         std::max(3 * k - 6, 1.0)),
               1e-5);
  const std::size_t per_view = 2 * points.size() + 3 * options.markers_in_body.size();
  const std::size_t n_views = views.size();
  const Eigen::Index n_params = static_cast<Eigen::Index>(12 + 6 * n_views);
  std::vector<Pose> C(n_views);
  for (std::size_t i = 0; i < n_views; ++i) C[i] = T_world_board * T_cam_board[i].inverse();
  Pose X = T_body_cam, W = T_world_board;
  auto view_residuals = [&](std::size_t i, const Pose& x, const Pose& w, const Pose& c,
                            Eigen::Ref<Eigen::VectorXd> r) {
    const Pose T_cam_board_i = c.inverse() * w;
    Eigen::Index k_out = 0;
    for (std::size_t j = 0; j < points.size(); ++j) {
      Eigen::Vector2d px;
      if (!project(camera, T_cam_board_i * points[j], px)) px = {1e6, 1e6};
      r(k_out++) = (px.x() - views[i].corners[j].x()) / sigma_px;
      r(k_out++) = (px.y() - views[i].corners[j].y()) / sigma_px;
    }
    const Pose T_world_body_i = c * x.inverse();
    for (std::size_t m = 0; m < options.markers_in_body.size(); ++m) {
      const Eigen::Vector3d& seen = views[i].markers_world[m];
      const Eigen::Vector3d e =
          seen.allFinite()
              ? Eigen::Vector3d((T_world_body_i * options.markers_in_body[m] - seen) / sigma_marker)
              : Eigen::Vector3d::Zero();
      r.segment<3>(k_out) = e;
      k_out += 3;
    }
  };
  const Eigen::Index n_res = static_cast<Eigen::Index>(per_view * n_views);
  auto all_residuals = [&](const Pose& x, const Pose& w, const std::vector<Pose>& c,
                           Eigen::VectorXd& r) {
    r.resize(n_res);
    for (std::size_t i = 0; i < n_views; ++i) {
      view_residuals(
          i, x, w, c[i],
          r.segment(static_cast<Eigen::Index>(i * per_view), static_cast<Eigen::Index>(per_view)));
    }
  };
  Eigen::VectorXd r;
  all_residuals(X, W, C, r);
  double joint_cost = r.squaredNorm(), lambda = 1e-3;
  const double h = 1e-7;
  for (int iteration = 0; iteration < 30; ++iteration) {
    // Jacobian by blocks: X and W touch every view, C_i only view i.
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n_res, n_params);
    Eigen::VectorXd plus(static_cast<Eigen::Index>(per_view)),
        minus(static_cast<Eigen::Index>(per_view));
    for (Eigen::Index p = 0; p < n_params; ++p) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d(p % 6) = h;
      for (std::size_t i = 0; i < n_views; ++i) {
        const bool is_view_param = p >= 12 && static_cast<std::size_t>((p - 12) / 6) == i;
        if (p >= 12 && !is_view_param) continue;
        const Pose xp = p < 6 ? perturb(X, d) : X, xm = p < 6 ? perturb(X, -d) : X;
        const Pose wp = (p >= 6 && p < 12) ? perturb(W, d) : W,
                   wm = (p >= 6 && p < 12) ? perturb(W, -d) : W;
        const Pose cp = is_view_param ? perturb(C[i], d) : C[i],
                   cm = is_view_param ? perturb(C[i], -d) : C[i];
        view_residuals(i, xp, wp, cp, plus);
        view_residuals(i, xm, wm, cm, minus);
        J.block(static_cast<Eigen::Index>(i * per_view), p, static_cast<Eigen::Index>(per_view),
                1) = (plus - minus) / (2 * h);
      }
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd Jtr = J.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() *= (1.0 + lambda);
      const Eigen::VectorXd step = A.ldlt().solve(-Jtr);
      const Pose x_new = perturb(X, step.segment<6>(0)), w_new = perturb(W, step.segment<6>(6));
      std::vector<Pose> c_new(n_views);
      for (std::size_t i = 0; i < n_views; ++i)
        c_new[i] = perturb(C[i], step.segment<6>(static_cast<Eigen::Index>(12 + 6 * i)));
      Eigen::VectorXd r_new;
      all_residuals(x_new, w_new, c_new, r_new);
      if (r_new.squaredNorm() < joint_cost) {
        const double gain = (joint_cost - r_new.squaredNorm()) / joint_cost;
        X = x_new;
        W = w_new;
        C = std::move(c_new);
        r = std::move(r_new);
        joint_cost = r.squaredNorm();
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        if (gain < 1e-10) iteration = 30;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  double px2 = 0, m2 = 0;
  for (std::size_t i = 0; i < n_views; ++i) {
    const auto seg =
        r.segment(static_cast<Eigen::Index>(i * per_view), static_cast<Eigen::Index>(per_view));
    px2 +=
        seg.head(static_cast<Eigen::Index>(2 * points.size())).squaredNorm() * sigma_px * sigma_px;
    m2 += seg.tail(static_cast<Eigen::Index>(3 * options.markers_in_body.size())).squaredNorm() *
          sigma_marker * sigma_marker;
  }
  out.T_body_cam = X;
  out.T_world_board = W;
  out.rms_px = std::sqrt(px2 / static_cast<double>(n_views * points.size()));
  out.marker_rms_m = std::sqrt(m2 / static_cast<double>(std::max<std::size_t>(marker_count, 1)));
  out.joint_fit = true;
  return out;
}

}  // namespace stepmap::calib
