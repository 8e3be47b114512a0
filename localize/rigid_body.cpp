#include "stepmap/localize/rigid_body.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace stepmap::localize {

namespace {

std::string label_of(std::span<const std::string> labels, std::size_t i) {
  return i < labels.size() ? "'" + labels[i] + "'" : "#" + std::to_string(i + 1);
}

}  // namespace

Result<RigidFit> fit_rigid_body(std::span<const Eigen::Vector3d> model,
                                std::span<const Eigen::Vector3d> observed,
                                std::span<const std::string> labels,
                                const RigidFitOptions& options) {
  if (model.size() != observed.size()) {
    return make_error("rigid body: " + std::to_string(model.size()) + " model markers but " +
                      std::to_string(observed.size()) + " observations");
  }
  std::vector<std::size_t> visible;
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (!model[i].allFinite()) {
      return make_error("rigid body: model marker " + label_of(labels, i) + " is not finite");
    }
    if (observed[i].allFinite()) visible.push_back(i);
  }
  if (visible.size() < 3) {
    return make_error("rigid body: " + std::to_string(visible.size()) + " of " +
                      std::to_string(model.size()) + " markers visible; at least three are needed");
  }
  const double n = static_cast<double>(visible.size());
  Eigen::Vector3d model_centroid = Eigen::Vector3d::Zero(), seen_centroid = Eigen::Vector3d::Zero();
  for (std::size_t i : visible) {
    model_centroid += model[i];
    seen_centroid += observed[i];
  }
  model_centroid /= n;
  seen_centroid /= n;

  Eigen::MatrixXd centred(visible.size(), 3);
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < visible.size(); ++k) {
    const Eigen::Vector3d a = model[visible[k]] - model_centroid;
    const Eigen::Vector3d b = observed[visible[k]] - seen_centroid;
    centred.row(static_cast<Eigen::Index>(k)) = a.transpose();
    cross += a * b.transpose();
  }
  // Collinearity: the second singular value of the centred model is sqrt(n) times the RMS
  // distance of the markers from their best-fit line.
  const Eigen::JacobiSVD<Eigen::MatrixXd> spread(centred);
  const double line_rms = spread.singularValues()(1) / std::sqrt(n);
  if (line_rms < options.min_spread_m) {
    return make_error("rigid body: the " + std::to_string(visible.size()) +
                      " visible markers are collinear (RMS " + std::to_string(line_rms * 1000) +
                      " mm from a line); the rotation about that line is undetermined");
  }

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d rotation = svd.matrixV() * fix * svd.matrixU().transpose();

  RigidFit fit;
  fit.T_world_body.linear() = rotation;
  fit.T_world_body.translation() = seen_centroid - rotation * model_centroid;
  fit.markers_used = visible.size();
  double sum_sq = 0;
  std::size_t worst = visible[0];
  for (std::size_t i : visible) {
    const double r = (fit.T_world_body * model[i] - observed[i]).norm();
    sum_sq += r * r;
    if (r > fit.max_residual_m) {
      fit.max_residual_m = r;
      worst = i;
    }
  }
  fit.rms_residual_m = std::sqrt(sum_sq / n);
  if (fit.max_residual_m > options.max_marker_residual_m) {
    return make_error("rigid body: inconsistent marker set: marker " + label_of(labels, worst) +
                      " is " + std::to_string(fit.max_residual_m * 1000) +
                      " mm from where the body puts it (limit " +
                      std::to_string(options.max_marker_residual_m * 1000) +
                      " mm): a swapped label, a ghost marker or a deformed body");
  }
  return fit;
}

std::vector<int> marker_columns(const MocapBody& body, const MocapTrial& trial) {
  std::vector<int> columns;
  for (const std::string& label : body.marker_labels) columns.push_back(trial.marker_index(label));
  return columns;
}

Result<RigidFit> fit_body_in_frame(const MocapBody& body, const MocapTrial& trial,
                                   std::span<const int> columns, std::size_t frame,
                                   const RigidFitOptions& options) {
  if (frame >= trial.frame_count()) {
    return make_error("body '" + body.name + "': frame " + std::to_string(frame) +
                      " is past the trial's " + std::to_string(trial.frame_count()) + " frames");
  }
  std::vector<Eigen::Vector3d> observed(body.markers_in_body.size(),
                                        Eigen::Vector3d::Constant(std::nan("")));
  for (std::size_t i = 0; i < observed.size() && i < columns.size(); ++i) {
    if (columns[i] >= 0) observed[i] = trial.at(frame, static_cast<std::size_t>(columns[i]));
  }
  auto fit = fit_rigid_body(body.markers_in_body, observed, body.marker_labels, options);
  if (!fit) {
    return make_error("body '" + body.name + "', frame " +
                      std::to_string(trial.first_frame + frame) + ": " + fit.message());
  }
  return fit;
}

Result<std::vector<Eigen::Vector3d>> markers_at_time(const MocapTrial& trial,
                                                     std::span<const int> columns, double t) {
  if (trial.frame_count() == 0 || !(t >= trial.times.front()) || !(t <= trial.times.back())) {
    return make_error("markers: time " + std::to_string(t) + " s is outside the trial");
  }
  const auto after = std::lower_bound(trial.times.begin(), trial.times.end(), t);
  const std::size_t b = static_cast<std::size_t>(after - trial.times.begin());
  const std::size_t a = b > 0 && trial.times[b] != t ? b - 1 : b;
  const double s = a == b ? 0.0 : (t - trial.times[a]) / (trial.times[b] - trial.times[a]);
  std::vector<Eigen::Vector3d> out;
  for (int column : columns) {
    if (column < 0) {
      out.push_back(Eigen::Vector3d::Constant(std::nan("")));
      continue;
    }
    const auto c = static_cast<std::size_t>(column);
    out.push_back((1 - s) * trial.at(a, c) + s * trial.at(b, c));  // NaN propagates
  }
  return out;
}

}  // namespace stepmap::localize
