// `stepmap demo`, paper 000's closed loop in simulation: on three seeds the HRP-2 reaches the
// moving goal through `lab-dynamic`, never sets a sole on an obstacle (the simulator's true
// footprints), replans at every stance change reusing the previous plan, and its maps, frame by
// frame, meet their bounds against the simulator's truth. The planner runs on an expansion budget
// instead of the wall-clock deadline so that the runs are the same on any machine and under the
// sanitizers; the budget (60 000) is about what the 0.8 s step cycle buys on the CI machine.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/height_map.h"
#include "core/occupancy_grid.h"
#include "tests/cli.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

class Demo : public ::testing::TestWithParam<int> {};

TEST_P(Demo, ReachesTheMovingGoalOffObstaclesReplanningEveryStep) {
  const int seed = GetParam();
  const fs::path dir = fs::temp_directory_path() / ("stepmap_demo_" + std::to_string(seed));
  fs::remove_all(dir);
  // Validation on the first seed only: it triples the device time.
  const std::string args = "demo --seed " + std::to_string(seed) +
                           " --expansions 60000 --no-video " + (seed == 1 ? "--validate " : "") +
                           "--out " + dir.string();
  const auto [code, output] = test::run_stepmap(args);
  std::printf("%s", output.c_str());
  if (output.find("no Vulkan") != std::string::npos && !std::getenv("STEPMAP_REQUIRE_VULKAN"))
    GTEST_SKIP() << "no Vulkan device";
  ASSERT_EQ(code, 0) << output;
  std::ifstream in(dir / "footsteps.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["reached"].get<bool>());
  const int steps = j["steps"].get<int>(), replans = j["replans"].get<int>();
  EXPECT_GT(steps, 20);  // the goal is 3 m away and moves: no shortcut
  // A replan at every stance change (and one before the first step); nearly all of them start
  // from the previous plan (the first one cannot, nor one after the box is put on the path).
  EXPECT_GE(replans, steps + 1);
  EXPECT_GE(j["replans_with_reuse"].get<int>(), 0.7 * replans);
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  EXPECT_LT(j["stance_error_mm_mean"].get<double>(), 15.0);
  // The experimenter put the box on the path.
  bool box_moved = false;
  for (const auto& e : j["log"]) {
    if (e.contains("event") && e["event"].get<std::string>().rfind("box_a put", 0) == 0)
      box_moved = true;
  }
  EXPECT_TRUE(box_moved);
  // Maps against the truth of each scored frame's instant, over what its sensors saw: the worst
  // frame's height RMSE within 15 mm (the frame right after the box lands carries its fresh edges;
  // the depth path's own bound is 1 cm over a whole walk), 90 % of the seen cells observed, and
  // the camera's obstacle IoU at least 0.9 on frames with obstacles in view (the path's own bound
  // is 0.95 at 1 cm cells; at the loop's 2 cm cells the boundary weighs twice as much).
  EXPECT_GE(j["map_scores"].size(), 5u);
  EXPECT_LT(j["height_rmse_m"].get<double>(), 0.015);
  EXPECT_GE(j["height_coverage"].get<double>(), 0.9);
  EXPECT_GE(j["camera_iou_frames"].get<int>(), 1);
  EXPECT_GE(j["camera_obstacle_iou"].get<double>(), 0.9);
  EXPECT_GE(j["camera_coverage"].get<double>(), 0.9);
  EXPECT_GT(j["bytes_up_per_step"].get<double>(), 640.0 * 480 * 3);  // the raw frames go up
  auto occupancy = read_occupancy_map((dir / "occupancy.yaml").string());
  auto heights = read_height_map((dir / "height.yaml").string());
  EXPECT_TRUE(occupancy.ok() && heights.ok());
  EXPECT_TRUE(fs::exists(dir / "report.md"));
  EXPECT_TRUE(fs::exists(dir / "footsteps.csv"));
  EXPECT_TRUE(fs::exists(dir / "step_000.png"));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Demo, ::testing::Values(1, 2, 3));

TEST(DemoBadInput, RefusedBeforeAnyWork) {
  // An unknown scene, an unknown robot, an unwritable folder, a goal on an obstacle.
  const fs::path scene = fs::temp_directory_path() / "stepmap_goal_on_box.yaml";
  {
    std::ofstream f(scene);
    f << "name: goal-on-box\narea: [4.0, 4.0]\nobjects:\n"
         "  - {name: box, type: box, size: [0.4, 0.4, 0.3], pose: [1.0, 0.0, 0]}\n"
         "goal: {pose: [1.0, 0.0, 0]}\nrobot: {start: [-1.5, 0.0, 0], waypoints: [[0.0, 0.0]]}\n";
  }
  for (const std::string& args :
       {std::string("demo --scene nowhere"), std::string("demo --robot asimo"),
        std::string("demo --out /proc/stepmap-demo"), "demo --scene " + scene.string()}) {
    const auto [c, o] = test::run_stepmap(args);
    EXPECT_EQ(c, 2) << args << ": " << o;
    EXPECT_FALSE(o.empty()) << args;
  }
  fs::remove(scene);
}

}  // namespace
}  // namespace stepmap
