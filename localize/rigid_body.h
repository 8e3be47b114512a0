#pragma once
// The pose of a mocap rigid body from the markers seen in one frame: the least-squares rigid
// transform between the body-frame marker model and the observed positions (Kabsch/Umeyama
// without scale). Occluded markers are left out; three or more non-collinear markers are needed.
// A set whose residual shows a marker that does not belong (a swapped label, a ghost) is
// refused, naming that marker, rather than returned as a pose that is silently wrong.
#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/mocap.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/pose.h"

namespace stepmap::localize {

struct RigidFitOptions {
  // A marker farther than this from its fitted position makes the set inconsistent. Marker noise
  // of 0.5 mm gives residuals near 1 mm at most; a swapped or ghost marker, centimetres.
  double max_marker_residual_m = 0.005;
  // RMS distance of the visible markers from their best-fit line below which the set is collinear
  // and the rotation about that line undetermined.
  double min_spread_m = 0.01;
};

struct RigidFit {
  Pose T_world_body = Pose::Identity();
  double rms_residual_m = 0;
  double max_residual_m = 0;
  std::size_t markers_used = 0;
};

// model[i] (body frame) corresponds to observed[i] (world frame); observed entries with any
// non-finite coordinate are occluded. `labels` name the markers in messages (may be empty).
Result<RigidFit> fit_rigid_body(std::span<const Eigen::Vector3d> model,
                                std::span<const Eigen::Vector3d> observed,
                                std::span<const std::string> labels = {},
                                const RigidFitOptions& options = {});

// Maps a body's markers onto a trial's columns by label, once; -1 where the trial lacks one.
std::vector<int> marker_columns(const MocapBody& body, const MocapTrial& trial);

// The body's pose in one frame of a trial (errors name the body and frame).
Result<RigidFit> fit_body_in_frame(const MocapBody& body, const MocapTrial& trial,
                                   std::span<const int> columns, std::size_t frame,
                                   const RigidFitOptions& options = {});

// The body's markers at a mocap time between two frames, each linearly interpolated (NaN where
// either neighbouring frame missed it); an error outside the trial.
Result<std::vector<Eigen::Vector3d>> markers_at_time(const MocapTrial& trial,
                                                     std::span<const int> columns, double t_mocap);

}  // namespace stepmap::localize
