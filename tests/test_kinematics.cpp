// The legs' kinematics: the analytic inverse against the forward chain on random reachable sole
// poses (both presets), unreachable poses refused, and the drawn body where the chain puts it.
#include <gtest/gtest.h>

#include <cmath>

#include "stepmap/core/kinematics.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/tracer.h"
#include "stepmap/tests/prng.h"

namespace stepmap {
namespace {

TEST(Kinematics, InverseMatchesForwardOnRandomSolePoses) {
  for (const char* name : {"hrp2", "nao"}) {
    auto robot = robot_preset(name);
    ASSERT_TRUE(robot.ok());
    const KinematicChain& c = robot->chain;
    test::Prng rng(61);
    int solved = 0;
    for (int trial = 0; trial < 500; ++trial) {
      const bool left = trial % 2 == 0;
      LegAngles q{};
      // Angles in a walking range, then the sole they give, then back.
      q[0] = rng.uniform(-0.4, 0.4);
      q[1] = rng.uniform(-0.3, 0.3);
      q[2] = rng.uniform(-0.8, 0.3);
      q[3] = rng.uniform(0.2, 1.6);
      q[4] = rng.uniform(-0.8, 0.4);
      q[5] = rng.uniform(-0.3, 0.3);
      const LegFrames forward = leg_forward(c, left, q);
      auto back = leg_inverse(c, left, forward.sole);
      ASSERT_TRUE(back.ok()) << name << ": " << back.message();
      const LegFrames again = leg_forward(c, left, *back);
      EXPECT_LT((again.sole.matrix() - forward.sole.matrix()).cwiseAbs().maxCoeff(), 1e-9)
          << name << " " << trial;
      for (int j = 0; j < 6; ++j)
        EXPECT_NEAR((*back)[static_cast<std::size_t>(j)], q[static_cast<std::size_t>(j)], 1e-7)
            << name << " joint " << j;
      ++solved;
    }
    EXPECT_EQ(solved, 500);
    // A sole beyond the leg's reach.
    Pose far = Pose::Identity();
    far.translation() = Eigen::Vector3d(0, 0, -(c.thigh + c.shin + c.ankle_height) - 0.05);
    auto out = leg_inverse(c, true, far);
    ASSERT_FALSE(out.ok());
    EXPECT_NE(out.message().find("reaches"), std::string::npos);
  }
}

TEST(Kinematics, DrawnBodyFollowsTheChain) {
  auto robot = robot_preset("hrp2");
  ASSERT_TRUE(robot.ok());
  Pose pelvis = Pose::Identity();
  pelvis.translation() = Eigen::Vector3d(1, 2, robot->chain.pelvis_height);
  Pose sole = Pose::Identity();
  sole.translation() = Eigen::Vector3d(0.05, 0.095, -robot->chain.pelvis_height);
  auto l = leg_inverse(robot->chain, true, sole);
  sole.translation().y() = -0.095;
  auto r = leg_inverse(robot->chain, false, sole);
  ASSERT_TRUE(l.ok() && r.ok());
  const auto boxes = robot_body_boxes(*robot, pelvis, *l, *r);
  ASSERT_EQ(boxes.size(), 9u);  // 2 x (thigh, shin, foot) + pelvis, torso, head
  // The left foot box stands on the floor at the sole's place.
  const Eigen::Vector3d foot = boxes[2].T_world_box.translation();
  EXPECT_NEAR(foot.x(), 1.05, 1e-9);
  EXPECT_NEAR(foot.y(), 2.095, 1e-9);
  EXPECT_NEAR(foot.z(), robot->chain.ankle_height / 2, 1e-9);
  // Traced, the foot is there: a level ray from the left side meets the left foot's side face
  // (the sole is 0.14 m wide) 5 cm above the floor; one beside the feet meets nothing.
  auto scene = sim::parse_scene("floor: {tile: 0}\n", "empty");
  ASSERT_TRUE(scene.ok()) << scene.message();
  auto traced = sim::TracedScene::build(*scene, 0, boxes);
  ASSERT_TRUE(traced.ok()) << traced.message();
  const std::vector<sim::Ray> rays{
      {Eigen::Vector3f(1.05f, 2.6f, 0.05f), Eigen::Vector3f(0, -1, 0), 1e30f},
      {Eigen::Vector3f(1.5f, 2.6f, 0.05f), Eigen::Vector3f(0, -1, 0), 10.0f}};
  std::vector<sim::Hit> hits(2);
  traced->trace(rays, hits);
  EXPECT_EQ(hits[0].object, sim::kRobotId);
  EXPECT_NEAR(hits[0].t, 2.6 - (2.095 + robot->foot_width / 2), 1e-5);
  EXPECT_EQ(hits[1].object, sim::kMissId);
  // The head box at the head's centre.
  EXPECT_NEAR(boxes.back().T_world_box.translation().z(),
              robot->chain.pelvis_height + robot->chain.pelvis_to_head.z(), 1e-12);
}

}  // namespace
}  // namespace stepmap
