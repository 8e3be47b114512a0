#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>  // needs Eigen first

#include "prng.h"
#include "stepmap/reference/warp_ground.h"
#include "stepmap/sim/floor_scene.h"

namespace stepmap {
namespace {

CameraModel wide_camera() {
  return CameraModel{
      640, 480, 480, 482, 322.5, 236, {-0.30, 0.11, 0.0008, -0.0005, -0.018, 0, 0, 0}};
}

// The reference's projection is the oracle, so it is itself checked against OpenCV's
// projectPoints on random floor points, rational distortion included.
TEST(ReferenceWarp, ProjectionMatchesOpenCvProjectPoints) {
  for (std::uint64_t seed : test::test_seeds({1, 2, 3})) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    test::Prng rng(seed);
    CameraModel cam = wide_camera();
    cam.distortion.k4 = rng.uniform(0.0, 0.2);
    cam.distortion.k5 = rng.uniform(-0.02, 0.02);
    cam.distortion.k6 = rng.uniform(0.0, 0.05);
    const Pose T = look_at({rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.5, 2)},
                           {rng.uniform(-2, 2), rng.uniform(-2, 2), 0})
                       .value();
    const double fold = fold_radius_sq(cam.distortion);

    const Pose T_cam_world = T.inverse();
    cv::Mat R, rvec, tvec;
    cv::eigen2cv(Eigen::Matrix3d(T_cam_world.linear()), R);
    cv::Rodrigues(R, rvec);
    cv::eigen2cv(Eigen::Vector3d(T_cam_world.translation()), tvec);
    cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
    const auto d = cam.distortion.as_opencv();
    cv::Mat dist(1, 8, CV_64F, const_cast<double*>(d.data()));

    // Draw until 200 points projected (a camera looking steeply down sees little of the square,
    // and its distortion folds early): every seed gets the same number of comparisons.
    int compared = 0;
    for (int n = 0; n < 50000 && compared < 200; ++n) {
      const double X = rng.uniform(-4, 4), Y = rng.uniform(-4, 4);
      const auto p = reference::project_floor_point(cam, T, X, Y, fold);
      if (p.outcome == reference::ProjectionOutcome::BehindCamera ||
          p.outcome == reference::ProjectionOutcome::BeyondFold) {
        continue;
      }
      std::vector<cv::Point3d> object = {{X, Y, 0}};
      std::vector<cv::Point2d> image;
      cv::projectPoints(object, rvec, tvec, K, dist, image);
      EXPECT_NEAR(p.u, image[0].x, 1e-6 * std::max(1.0, std::abs(image[0].x)));
      EXPECT_NEAR(p.v, image[0].y, 1e-6 * std::max(1.0, std::abs(image[0].y)));
      ++compared;
    }
    EXPECT_EQ(compared, 200);
  }
}

TEST(ReferenceWarp, OutcomesForBehindFoldAndOutside) {
  const CameraModel cam = wide_camera();
  const Pose T = look_at({0, 0, 1.5}, {2, 0, 0}).value();
  const double fold = fold_radius_sq(cam.distortion);
  EXPECT_EQ(reference::project_floor_point(cam, T, -3, 0, fold).outcome,
            reference::ProjectionOutcome::BehindCamera);
  EXPECT_EQ(reference::project_floor_point(cam, T, 2, 0, fold).outcome,
            reference::ProjectionOutcome::InImage);
  // Far to the side: the undistorted ray is beyond the fold radius of this barrel lens.
  const auto side = reference::project_floor_point(cam, T, 0.5, 3, fold);
  EXPECT_EQ(side.outcome, reference::ProjectionOutcome::BeyondFold);
  EXPECT_GE(side.r2, fold);
}

// Accuracy against truth: the analytic floor's colour at each written cell centre, away from
// colour edges (where bilinear sampling of an anti-aliased edge blends both sides).
TEST(ReferenceWarp, ReconstructsTheTrueFloorColours) {
  const sim::FloorScene scene = sim::lab_floor_scene();
  const CameraModel cam = wide_camera();
  const Pose T = look_at({-1.0, -1.2, 1.45}, {0.3, 0.1, 0}).value();
  const ImageRGB8 image = sim::render_floor_view(scene, cam, T, 2);
  FloorMosaic mosaic = FloorMosaic::blank(GridSpec{-2, -2, 0.01, 400, 400});
  ASSERT_TRUE(reference::warp_ground(image, cam, T, 7, mosaic).ok());

  std::size_t compared = 0, matching = 0;
  for (std::uint32_t j = 0; j < 400; ++j) {
    for (std::uint32_t i = 0; i < 400; ++i) {
      const std::size_t cell = mosaic.grid.index(i, j);
      if (mosaic.last_seen[cell] == kNeverSeen) continue;
      EXPECT_EQ(mosaic.last_seen[cell], 7u);
      const double X = mosaic.grid.cell_centre_x(i), Y = mosaic.grid.cell_centre_y(j);
      if (sim::distance_to_colour_edge(scene, X, Y) < 0.02) continue;
      const sim::Rgb truth = sim::floor_colour(scene, X, Y);
      bool ok = true;
      for (int c = 0; c < 3; ++c) ok &= std::abs(channel_of(mosaic.rgba[cell], c) - truth[c]) <= 2;
      ++compared;
      matching += ok;
    }
  }
  EXPECT_GT(compared, 20000u);
  EXPECT_GE(static_cast<double>(matching) / compared, 0.999) << matching << " of " << compared;
}

TEST(ReferenceWarp, BadFrameLeavesMosaicUntouched) {
  const CameraModel cam = wide_camera();
  FloorMosaic mosaic = FloorMosaic::blank(GridSpec{-2, -2, 0.05, 80, 80});
  mosaic.rgba.assign(mosaic.rgba.size(), 0x12345678u);
  const FloorMosaic before = mosaic;
  ImageRGB8 wrong(320, 240);
  const Pose T = look_at({0, 0, 1.5}, {1, 0, 0}).value();
  auto s = reference::warp_ground(wrong, cam, T, 1, mosaic);
  EXPECT_FALSE(s.ok());
  Pose degenerate = T;
  degenerate.linear() *= 2.0;
  ImageRGB8 right(640, 480);
  EXPECT_FALSE(reference::warp_ground(right, cam, degenerate, 1, mosaic).ok());
  EXPECT_EQ(mosaic.rgba, before.rgba);
  EXPECT_EQ(mosaic.last_seen, before.last_seen);
}

}  // namespace
}  // namespace stepmap
