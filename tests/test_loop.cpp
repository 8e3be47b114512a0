// `stepmap loop`, the closed loop of paper 000 in simulation (in progress toward `stepmap demo`):
// a short run on `lab-dynamic` maps with both device paths in one submit per step, replans at
// every stance change, never puts a sole on an obstacle, and its maps meet their bounds against
// the simulator's truth.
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

TEST(Loop, ShortRunMapsReplansAndStaysOffObstacles) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_loop";
  fs::remove_all(dir);
  const auto [code, output] =
      test::run_stepmap("loop --seed 2 --steps 6 --no-video --validate --out " + dir.string());
  std::printf("%s", output.c_str());
  if (output.find("no Vulkan") != std::string::npos && !std::getenv("STEPMAP_REQUIRE_VULKAN"))
    GTEST_SKIP() << "no Vulkan device";
  // Six steps do not reach the goal 3 m away: the run stops at its step limit (exit 2).
  ASSERT_TRUE(code == 0 || code == 2) << output;
  std::ifstream in(dir / "footsteps.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["steps"].get<int>(), 6);
  EXPECT_GE(j["replans"].get<int>(), 6);
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  EXPECT_LT(j["stance_error_mm_mean"].get<double>(), 15.0);
  EXPECT_GT(j["height_cells"].get<int>(), 1000);
  EXPECT_LT(j["height_rmse_m"].get<double>(), 0.02);
  EXPECT_GT(j["camera_obstacle_iou"].get<double>(), 0.6);
  EXPECT_GT(j["bytes_up_per_step"].get<double>(), 640.0 * 480 * 3);  // the raw frames go up
  auto occupancy = read_occupancy_map((dir / "occupancy.yaml").string());
  auto heights = read_height_map((dir / "height.yaml").string());
  EXPECT_TRUE(occupancy.ok() && heights.ok());
  EXPECT_TRUE(fs::exists(dir / "report.md"));
  EXPECT_TRUE(fs::exists(dir / "footsteps.csv"));
  EXPECT_TRUE(fs::exists(dir / "step_000.png"));

  // Bad input before any work: an unknown scene, an unknown robot, an unwritable folder.
  for (const char* args :
       {"loop --scene nowhere", "loop --robot asimo", "loop --out /proc/stepmap-loop"}) {
    const auto [c, o] = test::run_stepmap(args);
    EXPECT_EQ(c, 2) << args << ": " << o;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stepmap
