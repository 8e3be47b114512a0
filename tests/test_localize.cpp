// Rigid-body localization and the pose history, against exact poses: recovery, accuracy at the
// simulated marker noise (0.5 mm), occlusion, refusal of collinear and inconsistent sets, and
// interpolation at sensor timestamps.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stepmap/localize/pose_history.h"
#include "stepmap/localize/rigid_body.h"
#include "stepmap/tests/prng.h"

namespace stepmap {
namespace {

using localize::fit_rigid_body;
using localize::PoseHistory;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = std::numbers::pi / 180.0;

Pose random_pose(test::Prng& rng) {
  const Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  return make_pose({rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0, 2)}, q.normalized());
}

double rotation_error_deg(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDeg;
}

// A head-mounted marker tree: four markers 0.26-0.30 m from their centroid, no two distances
// alike, not coplanar. See the accuracy test for why the arms are this long.
std::vector<Eigen::Vector3d> head_tree() {
  return {{0.27, 0.04, 0.02}, {-0.14, 0.25, 0.05}, {-0.17, -0.21, 0.09}, {0.04, -0.08, 0.27}};
}

TEST(RigidBody, RecoversExactPoses) {
  test::Prng rng(21);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 3 + rng.below(5);
    std::vector<Eigen::Vector3d> model, seen;
    const Pose truth = random_pose(rng);
    for (std::size_t i = 0; i < n; ++i) {
      model.emplace_back(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
      seen.push_back(truth * model.back());
    }
    auto fit = fit_rigid_body(model, seen);
    ASSERT_TRUE(fit.ok()) << fit.message();
    EXPECT_LT((fit->T_world_body.matrix() - truth.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(fit->rms_residual_m, 1e-9);
    EXPECT_EQ(fit->markers_used, n);
  }
}

TEST(RigidBody, AccuracyAtSimulatedMarkerNoise) {
  // sigma = 0.5 mm per coordinate (the simulator's mocap noise). The rotation error about an
  // axis is about sigma / sqrt(sum of squared marker distances from that axis): 0.5 mm / 0.41 m
  // = 0.07 deg for this tree (measured 0.069). The bound of 0.1 deg is taken per axis, RMS; the
  // error vector's magnitude is sqrt(3) times larger (0.12 deg), and a tree of 15 cm arms would
  // double both (the limit is the marker noise, not the fit). Bounds are RMS over 4000 draws,
  // so a correct fit cannot fail them by chance.
  test::Prng rng(22);
  const auto model = head_tree();
  double sum_t2 = 0, sum_axis2 = 0, worst_t = 0;
  const int draws = 4000;
  for (int k = 0; k < draws; ++k) {
    const Pose truth = random_pose(rng);
    std::vector<Eigen::Vector3d> seen;
    for (const auto& m : model) {
      seen.push_back(truth * m +
                     0.0005 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
    }
    auto fit = fit_rigid_body(model, seen);
    ASSERT_TRUE(fit.ok()) << fit.message();
    const double dt = (fit->T_world_body.translation() - truth.translation()).norm();
    const Eigen::AngleAxisd err(truth.linear().transpose() * fit->T_world_body.linear());
    const Eigen::Vector3d axis_error = err.angle() * err.axis() / kDeg;
    sum_t2 += dt * dt;
    sum_axis2 += axis_error.squaredNorm() / 3.0;
    worst_t = std::max(worst_t, dt);
  }
  const double rms_t = std::sqrt(sum_t2 / draws), rms_axis_deg = std::sqrt(sum_axis2 / draws);
  std::printf(
      "rigid body at 0.5 mm noise: RMS position %.3f mm (worst %.3f), RMS rotation %.4f "
      "deg per axis\n",
      rms_t * 1000, worst_t * 1000, rms_axis_deg);
  EXPECT_LE(rms_t, 0.001);
  EXPECT_LE(rms_axis_deg, 0.1);
}

TEST(RigidBody, WorksWithThreeOfFourMarkers) {
  test::Prng rng(23);
  const auto model = head_tree();
  const Pose truth = random_pose(rng);
  for (std::size_t hidden = 0; hidden < model.size(); ++hidden) {
    std::vector<Eigen::Vector3d> seen;
    for (const auto& m : model) seen.push_back(truth * m);
    seen[hidden] = Eigen::Vector3d(kNaN, 0, 0);
    auto fit = fit_rigid_body(model, seen);
    ASSERT_TRUE(fit.ok()) << fit.message();
    EXPECT_EQ(fit->markers_used, 3u);
    EXPECT_LT(rotation_error_deg(fit->T_world_body, truth), 1e-6);
  }
}

TEST(RigidBody, RefusesTooFewCollinearAndInconsistentSets) {
  const auto model = head_tree();
  const std::vector<std::string> labels{"h1", "h2", "h3", "h4"};
  const Pose truth =
      make_pose({1, 2, 1.5}, Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())));
  std::vector<Eigen::Vector3d> seen;
  for (const auto& m : model) seen.push_back(truth * m);

  auto two = seen;
  two[0] = two[1] = Eigen::Vector3d::Constant(kNaN);
  auto fit = fit_rigid_body(model, two, labels);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.message().find("2 of 4 markers visible"), std::string::npos) << fit.message();

  const std::vector<Eigen::Vector3d> line_model{{0, 0, 0}, {0.1, 0, 0}, {0.25, 0.001, 0}};
  std::vector<Eigen::Vector3d> line_seen;
  for (const auto& m : line_model) line_seen.push_back(truth * m);
  fit = fit_rigid_body(line_model, line_seen);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.message().find("collinear"), std::string::npos) << fit.message();

  auto moved = seen;
  moved[2] += Eigen::Vector3d(0.03, 0, 0);  // a swapped or ghost marker
  fit = fit_rigid_body(model, moved, labels);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.message().find("inconsistent"), std::string::npos) << fit.message();

  auto bad_model = model;
  bad_model[1].y() = kNaN;
  EXPECT_FALSE(fit_rigid_body(bad_model, seen, labels).ok());
  EXPECT_FALSE(fit_rigid_body(model, std::span(seen).first(3), labels).ok());
}

TEST(RigidBody, FitsABodyInATrialByLabel) {
  MocapBody body{"head", {"a", "b", "c", "d"}, head_tree(), "", std::nullopt};
  MocapTrial trial;
  trial.rate_hz = 240;
  trial.labels = {"x", "d", "b", "a"};  // "c" is not in the file: always occluded
  const Pose truth = make_pose({0.5, 0, 1.2}, Eigen::Quaterniond::Identity());
  trial.times = {0.0};
  trial.positions = {Eigen::Vector3d(9, 9, 9), truth * head_tree()[3], truth * head_tree()[1],
                     truth * head_tree()[0]};
  const auto columns = localize::marker_columns(body, trial);
  EXPECT_EQ(columns, (std::vector<int>{3, 2, -1, 1}));
  auto fit = localize::fit_body_in_frame(body, trial, columns, 0);
  ASSERT_TRUE(fit.ok()) << fit.message();
  EXPECT_LT((fit->T_world_body.translation() - truth.translation()).norm(), 1e-12);
  auto past = localize::fit_body_in_frame(body, trial, columns, 1);
  EXPECT_FALSE(past.ok());
}

// --- Pose history ------------------------------------------------------------------------------

Pose screw(double t) {  // constant velocity along a line and about a fixed axis
  return make_pose(
      Eigen::Vector3d(0.3 * t, -0.1 * t, 1.0 + 0.05 * t),
      Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * t, Eigen::Vector3d(1, 2, 3).normalized())));
}

TEST(PoseHistory, InterpolatesExactlyAlongAScrew) {
  PoseHistory history;
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(history.push(i / 240.0, screw(i / 240.0)).ok());
  test::Prng rng(31);
  for (int k = 0; k < 200; ++k) {
    const double t = rng.uniform(0, 49 / 240.0);
    auto pose = history.at_mocap_time(t);
    ASSERT_TRUE(pose.ok()) << pose.message();
    EXPECT_LT((pose->matrix() - screw(t).matrix()).cwiseAbs().maxCoeff(), 1e-12) << t;
  }
}

TEST(PoseHistory, AppliesTheClockOffsetAndRefusesExtrapolation) {
  localize::PoseHistoryOptions options;
  options.capacity = 10;
  options.sensor_to_mocap_offset_s = 0.0125;
  PoseHistory history(options);
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(history.push(i / 240.0, screw(i / 240.0)).ok());
  EXPECT_EQ(history.size(), 10u);  // the oldest dropped
  EXPECT_DOUBLE_EQ(history.oldest().t, 20 / 240.0);
  const double t_sensor = 25.5 / 240.0 - 0.0125;
  auto pose = history.at_sensor_time(t_sensor);
  ASSERT_TRUE(pose.ok()) << pose.message();
  EXPECT_LT((pose->matrix() - screw(25.5 / 240.0).matrix()).cwiseAbs().maxCoeff(), 1e-12);

  auto before = history.at_mocap_time(19.5 / 240.0);
  ASSERT_FALSE(before.ok());
  EXPECT_NE(before.message().find("outside the history"), std::string::npos);
  EXPECT_FALSE(history.at_mocap_time(29.01 / 240.0).ok());
  EXPECT_FALSE(history.at_sensor_time(kNaN).ok());
  EXPECT_FALSE(history.push(29 / 240.0, screw(0)).ok());  // time does not increase
  Pose sheared = screw(1);
  sheared.linear()(0, 1) += 0.1;
  EXPECT_FALSE(history.push(1.0, sheared).ok());
  EXPECT_EQ(history.size(), 10u);  // refused frames change nothing
}

TEST(PoseHistory, RefusesToInterpolateAcrossAnOcclusionGap) {
  PoseHistory history;
  ASSERT_TRUE(history.push(0.0, screw(0)).ok());
  ASSERT_TRUE(history.push(0.2, screw(0.2)).ok());  // 200 ms without the body
  auto pose = history.at_mocap_time(0.1);
  ASSERT_FALSE(pose.ok());
  EXPECT_NE(pose.message().find("gap"), std::string::npos);
  EXPECT_TRUE(history.at_mocap_time(0.2).ok());  // exactly on a frame is fine
}

// A walking head: forward motion with lateral sway and vertical bob at the step frequency, and
// small rotations, tracked by a 240 Hz mocap with 0.5 mm noise and 8 ms latency; a 30 Hz sensor
// asks for its pose. Error against the true pose at the sensor's exposure time.
Pose walking_head(double t) {
  const double f = 1.25;  // steps per second
  const Eigen::Vector3d p(0.2 * t, 0.04 * std::sin(std::numbers::pi * f * t),
                          1.45 + 0.012 * std::sin(2 * std::numbers::pi * f * t));
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(0.05 * std::sin(std::numbers::pi * f * t), Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(0.03 * std::sin(std::numbers::pi * f * t + 0.4),
                         Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  Pose pose = Pose::Identity();
  pose.linear() = r;
  pose.translation() = p;
  return pose;
}

TEST(PoseHistory, InterpolatedPoseAccuracyWhileWalking) {
  test::Prng rng(32);
  const auto model = head_tree();
  const double latency = 0.008;  // mocap stamps lag the true time
  localize::PoseHistoryOptions options;
  options.sensor_to_mocap_offset_s = latency;
  PoseHistory history(options);
  double sum_t2 = 0, sum_axis2 = 0;
  int queries = 0;
  for (int frame = 0; frame < 240 * 8; ++frame) {
    const double t_true = frame / 240.0;
    const Pose truth = walking_head(t_true);
    std::vector<Eigen::Vector3d> seen;
    for (const auto& m : model) {
      seen.push_back(truth * m +
                     0.0005 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
    }
    if (rng.uniform() < 0.05) seen[rng.below(4)] = Eigen::Vector3d::Constant(kNaN);  // dropout
    auto fit = fit_rigid_body(model, seen);
    ASSERT_TRUE(fit.ok()) << fit.message();
    ASSERT_TRUE(history.push(t_true + latency, fit->T_world_body).ok());
    // The sensor's frames at 30 Hz, off the mocap grid by a third of a frame.
    if (frame % 8 == 4 && frame > 8) {
      const double t_sensor = (frame - 2.33) / 240.0;
      auto pose = history.at_sensor_time(t_sensor);
      ASSERT_TRUE(pose.ok()) << pose.message();
      const Pose exact = walking_head(t_sensor);
      const Eigen::AngleAxisd err(exact.linear().transpose() * pose->linear());
      sum_t2 += (pose->translation() - exact.translation()).squaredNorm();
      sum_axis2 += (err.angle() * err.axis() / kDeg).squaredNorm() / 3.0;
      ++queries;
    }
  }
  const double rms_t = std::sqrt(sum_t2 / queries), rms_axis = std::sqrt(sum_axis2 / queries);
  std::printf("interpolated head pose over %d sensor frames: RMS %.3f mm, %.4f deg per axis\n",
              queries, rms_t * 1000, rms_axis);
  EXPECT_LE(rms_t, 0.001);
  EXPECT_LE(rms_axis, 0.1);
}

// A head tracked as by the simulator: the walking head's markers with 0.5 mm noise at 240 Hz
// over 6 s, fitted frame by frame.
PoseHistory noisy_walking_track(test::Prng& rng, double (*yaw)(double)) {
  localize::PoseHistoryOptions options;
  options.capacity = 240 * 6 + 1;
  PoseHistory history(options);
  const auto model = head_tree();
  for (int frame = 0; frame <= 240 * 6; ++frame) {
    const double t = frame / 240.0;
    Pose truth = walking_head(t);
    truth.linear() = Eigen::AngleAxisd(yaw(t), Eigen::Vector3d::UnitZ()) * truth.linear();
    std::vector<Eigen::Vector3d> seen;
    for (const auto& m : model) {
      seen.push_back(truth * m +
                     0.0005 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
    }
    auto fit = fit_rigid_body(model, seen);
    EXPECT_TRUE(fit.ok());
    if (fit) {
      EXPECT_TRUE(history.push(t, fit->T_world_body).ok());
    }
  }
  return history;
}

double no_extra_yaw(double) {
  return 0.0;
}
// A head that shakes: 0.3 rad at 2.5 Hz, far quicker than the walk's own turns.
double shaking_yaw(double t) {
  return 0.3 * std::sin(2 * std::numbers::pi * 2.5 * t);
}

TEST(PoseHistory, SmoothingIsExactOnAQuadraticMotionAndTakesOutMarkerNoise) {
  // A motion quadratic in time, in position and in rotation vector: the fit reproduces it.
  const auto quadratic = [](double t) {
    Pose p = Pose::Identity();
    p.translation() = Eigen::Vector3d(0.2 * t + 0.5 * t * t, -0.1 * t, 1.4 - 0.3 * t * t);
    p.linear() =
        Eigen::AngleAxisd(0.3 + 0.4 * t - 0.2 * t * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return p;
  };
  PoseHistory exact({.capacity = 500});
  for (int i = 0; i <= 480; ++i) ASSERT_TRUE(exact.push(i / 240.0, quadratic(i / 240.0)).ok());
  for (double t : {0.3, 0.77, 1.2345, 1.6}) {
    auto s = exact.smoothed_at_mocap_time(t, 0.05, 0.2);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_LT((s->matrix() - quadratic(t).matrix()).cwiseAbs().maxCoeff(), 1e-9) << t;
  }
  // Refused: a window not positive, too few frames on one side (at the track's end), a gap.
  EXPECT_FALSE(exact.smoothed_at_mocap_time(1.0, 0.0).ok());
  EXPECT_FALSE(exact.smoothed_at_mocap_time(2.0 - 1 / 480.0, 0.05).ok());
  PoseHistory gapped;
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(gapped.push(i / 240.0, quadratic(i / 240.0)).ok());
  for (int i = 40; i < 60; ++i) ASSERT_TRUE(gapped.push(i / 240.0, quadratic(i / 240.0)).ok());
  auto across = gapped.smoothed_at_mocap_time(18 / 240.0, 0.1);
  ASSERT_FALSE(across.ok());
  EXPECT_NE(across.message().find("gap"), std::string::npos) << across.message();

  // Marker noise: the smoothed rotation is several times closer to the truth than the
  // interpolated one, the position closer too.
  test::Prng rng(33);
  const PoseHistory track = noisy_walking_track(rng, no_extra_yaw);
  double raw_rot = 0, smooth_rot = 0, raw_pos = 0, smooth_pos = 0;
  int n = 0;
  for (double t = 1.0; t < 5.0; t += 0.0371) {
    const Pose truth = walking_head(t);
    auto raw = track.at_mocap_time(t);
    auto smooth = track.smoothed_at_mocap_time(t, 0.04, 0.15);
    ASSERT_TRUE(raw.ok() && smooth.ok());
    raw_rot += std::pow(Eigen::AngleAxisd(truth.linear().transpose() * raw->linear()).angle(), 2);
    smooth_rot +=
        std::pow(Eigen::AngleAxisd(truth.linear().transpose() * smooth->linear()).angle(), 2);
    raw_pos += (raw->translation() - truth.translation()).squaredNorm();
    smooth_pos += (smooth->translation() - truth.translation()).squaredNorm();
    ++n;
  }
  std::printf("rotation rms: interpolated %.3f mrad, smoothed %.3f mrad; position %.3f / %.3f mm\n",
              1e3 * std::sqrt(raw_rot / n), 1e3 * std::sqrt(smooth_rot / n),
              1e3 * std::sqrt(raw_pos / n), 1e3 * std::sqrt(smooth_pos / n));
  EXPECT_LT(smooth_rot, raw_rot / 9);  // a third of the rms or less
  EXPECT_LT(smooth_pos, raw_pos / 2);
}

TEST(PoseHistory, CrossValidationWidensTheWindowForASteadyHeadAndNarrowsItForAShakingOne) {
  const std::vector<double> windows{0.02, 0.04, 0.08, 0.15, 0.25, 0.4};
  test::Prng rng(34);
  auto steady = noisy_walking_track(rng, no_extra_yaw).choose_smoothing_windows(windows);
  ASSERT_TRUE(steady.ok()) << steady.message();
  auto shaking = noisy_walking_track(rng, shaking_yaw).choose_smoothing_windows(windows);
  ASSERT_TRUE(shaking.ok()) << shaking.message();
  std::printf(
      "steady head: position +- %.0f ms, rotation +- %.0f ms; shaking head: rotation +- "
      "%.0f ms\n",
      1e3 * steady->position_s, 1e3 * steady->rotation_s, 1e3 * shaking->rotation_s);
  EXPECT_GT(steady->frames_scored, 200u);
  EXPECT_GE(steady->rotation_s, 0.15);
  EXPECT_LE(shaking->rotation_s, 0.08);
  EXPECT_LT(shaking->rotation_s, steady->rotation_s);
  // Refused: no candidates, a window that is not positive, a track shorter than the windows.
  EXPECT_FALSE(noisy_walking_track(rng, no_extra_yaw).choose_smoothing_windows({}).ok());
  const std::vector<double> bad{0.05, -0.1};
  EXPECT_FALSE(noisy_walking_track(rng, no_extra_yaw).choose_smoothing_windows(bad).ok());
  PoseHistory short_track;
  for (int i = 0; i < 30; ++i)
    ASSERT_TRUE(short_track.push(i / 240.0, walking_head(i / 240.0)).ok());
  EXPECT_FALSE(short_track.choose_smoothing_windows(windows).ok());
}

}  // namespace
}  // namespace stepmap
