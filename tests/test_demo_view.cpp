// The planner's view over a whole run of the demo's closed loop, as `stepmap demo` wires it (the
// simulated head sensors and the maps on the device, the experimenter putting a box in the way,
// the margins relaxed when it boxes the robot in): at every decision the planner's terrain, fed
// only the boxes of cells that changed, equals a terrain made from the maps of that frame whole.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>

#include "stepmap/apps/demo_world.h"
#include "stepmap/apps/sim_loop.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/loop/closed_loop.h"
#include "stepmap/loop/planner_view.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/walk.h"
#include "vulkan_fixture.h"

namespace stepmap {
namespace {

// Forwards to the demo's observer (the experimenter) and checks the planner's terrain.
class TerrainCheck final : public loop::LoopObserver {
 public:
  TerrainCheck(loop::LoopObserver& demo, const loop::LoopSettings& settings,
               const RobotModel& robot)
      : demo_(demo), settings_(settings), robot_(robot) {}
  void before_frame(const loop::Tick& tick) override { demo_.before_frame(tick); }
  void decided(const loop::Tick& tick, const loop::Percept& percept,
               const planner::FootstepPlanner& planner, const std::vector<planner::Footstep>& plan,
               bool at_goal) override {
    demo_.decided(tick, percept, planner, plan, at_goal);
    const double margin = tick.entry->contains("margin_m") ? (*tick.entry)["margin_m"].get<double>()
                                                           : settings_.view.margins.front();
    relaxed += tick.entry->contains("margin_m");
    const loop::Soles soles{{percept.stance.left, percept.stance.right}, percept.sole_z};
    OccupancyGrid occupancy;
    HeightMap heights;
    ASSERT_TRUE(loop::make_planner_view(settings_.view, robot_, settings_.planner,
                                        *percept.occupancy, percept.heights, soles, margin,
                                        occupancy, heights)
                    .ok());
    auto whole = planner::Terrain::create(occupancy, heights, settings_.view.flat_obstacles);
    ASSERT_TRUE(whole.ok());
    const planner::Terrain& fed = planner.terrain();
    ASSERT_EQ(fed.occupancy()->cells, whole->occupancy()->cells) << "stance change " << tick.k;
    ASSERT_EQ(0, std::memcmp(fed.heights()->height.data(), whole->heights()->height.data(),
                             heights.height.size() * sizeof(float)))
        << "stance change " << tick.k;
    const GridSpec& g = whole->primary_grid();
    for (std::uint32_t j = 0; j < g.height; ++j) {
      for (std::uint32_t i = 0; i < g.width; ++i) {
        ASSERT_EQ(fed.standable_cell(i, j), whole->standable_cell(i, j));
        ASSERT_EQ(std::bit_cast<std::uint64_t>(fed.obstacle_height_cell(i, j)),
                  std::bit_cast<std::uint64_t>(whole->obstacle_height_cell(i, j)));
      }
    }
    ++checked;
  }
  void no_plan(const loop::Tick& tick, const loop::Percept& percept, const std::string& reason,
               const OccupancyGrid& occupancy, const HeightMap& heights, bool first) override {
    demo_.no_plan(tick, percept, reason, occupancy, heights, first);
  }
  void stepped(const loop::Tick& tick, const loop::Percept& percept, const loop::Landing& landing,
               const planner::PlanResult& plan) override {
    demo_.stepped(tick, percept, landing, plan);
  }
  int checked = 0, relaxed = 0;

 private:
  loop::LoopObserver& demo_;
  const loop::LoopSettings& settings_;
  const RobotModel& robot_;
};

class DemoView : public test::VulkanTest {};

TEST_F(DemoView, TerrainFedByChangedBoxesEqualsOneMadeFromTheWholeMapsOverADemoRun) {
  auto scene = sim::load_scene("lab-dynamic");
  auto robot = load_robot("hrp2");
  auto grid = parse_grid("-2,-2,4,4,0.02");
  ASSERT_TRUE(scene.ok() && robot.ok() && grid.ok());
  const apps::DemoRig rig = apps::make_demo_rig(*robot, false, 1);
  auto classes = apps::learn_classes(*scene, rig.camera_rays);
  ASSERT_TRUE(classes.ok()) << classes.message();
  auto map_settings = apps::demo_map_settings(rig, *grid, std::move(*classes));
  ASSERT_TRUE(map_settings.ok()) << map_settings.message();
  auto maps = mapping::create_vulkan_map_builder(ctx(), *map_settings);
  ASSERT_TRUE(maps.ok()) << maps.message();

  sim::ScriptedWalk walk =
      sim::ScriptedWalk::standing(*robot, sim::walk_parameters_for(*robot), scene->robot_start_x,
                                  scene->robot_start_y, scene->robot_start_yaw);
  const loop::LoopSettings settings = apps::demo_loop_settings(*robot, 60, 1.5, 60000);
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "demo_view";
  std::filesystem::create_directories(out);
  apps::DemoPerception perception(*scene, walk, *robot, rig, **maps,
                                  apps::DemoSensing{1, false, 0, out.string()});
  apps::MocapGoal goal(*robot);
  apps::SimStepper stepper(walk, *scene, *robot, 0.005, 1, 51);
  auto log = loop::RunLog::open((out / "footsteps.csv").string());
  ASSERT_TRUE(log.ok());
  apps::DemoObserver demo(*scene, walk, *robot, perception,
                          apps::DemoObserver::Settings{60, false, false, out.string()});
  TerrainCheck check(demo, settings, *robot);
  ASSERT_TRUE(loop::run_closed_loop(settings, *robot, perception, goal, stepper, check, *log).ok());
  EXPECT_TRUE(log->totals.reached) << log->totals.stop_reason;
  EXPECT_GT(check.checked, 20);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace stepmap
