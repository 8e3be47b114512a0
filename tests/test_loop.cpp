// `stepmap demo`, paper 000's closed loop in simulation: on three seeds the HRP-2 reaches the
// moving goal through `lab-dynamic`, never sets a sole on an obstacle (the simulator's true
// footprints), replans at every stance change reusing the previous plan, and its maps, frame by
// frame, meet their bounds against the simulator's truth. The planner runs on an expansion budget
// instead of the wall-clock deadline so that the runs are the same on any machine and under the
// sanitizers; the budget (60 000) is about what the 0.8 s step cycle buys on the CI machine.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "stepmap/core/height_map.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/tests/cli.h"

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
  EXPECT_EQ(j["schema"], 1);
  const int steps = j["steps"].get<int>(), replans = j["replans"].get<int>();
  EXPECT_GT(steps, 20);  // the goal is 3 m away and moves: no shortcut
  // A replan at every stance change but the last, at the goal; nearly all of them start from the
  // previous plan (the first one cannot, nor one after the box is put on the path).
  EXPECT_GE(replans, steps);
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
  // Over all scored frames together, as the paths state theirs over a walk: the depth path's
  // 1 cm holds as it is; the camera's IoU is held to 0.93 at these 2 cm cells.
  EXPECT_LE(j["height_rmse_all_frames_m"].get<double>(), 0.01);
  EXPECT_GE(j["camera_obstacle_iou_all_frames"].get<double>(), 0.93);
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

// Both backends on one seed: each reaches the goal; over the first frames their maps agree
// cell for cell within the conformance tolerances of the paths, and their plans' costs within 2 %.
// Tolerances: the warp's colours may differ by one count of rounding between the float kernel and
// the double reference, which can flip a cell at a colour threshold, so 99.5 % of the occupancy
// cells must agree (the kernels themselves are exact on the same mosaic); the depth points agree
// to the point transform's tolerance, so a point near a cell boundary may fall into the
// neighbour: 99 % of the cells known in both within 1 mm, and known-ness the same on 99.5 %.
TEST(DemoBackends, VulkanAndReferenceAgree) {
  const fs::path base = fs::temp_directory_path() / "stepmap_demo_backends";
  fs::remove_all(base);
  nlohmann::json runs[2];
  const char* backends[2] = {"vulkan", "reference"};
  for (int b = 0; b < 2; ++b) {
    const fs::path dir = base / backends[b];
    const auto [code, output] =
        test::run_stepmap(std::string("demo --seed 1 --expansions 60000 --no-video --keep-frames 3 "
                                      "--backend ") +
                          backends[b] + " --out " + dir.string());
    std::printf("%s", output.c_str());
    if (output.find("no Vulkan") != std::string::npos && !std::getenv("STEPMAP_REQUIRE_VULKAN"))
      GTEST_SKIP() << "no Vulkan device";
    ASSERT_EQ(code, 0) << backends[b] << ": " << output;
    std::ifstream in(dir / "footsteps.json");
    runs[b] = nlohmann::json::parse(in);
    EXPECT_TRUE(runs[b]["reached"].get<bool>()) << backends[b];
  }
  for (int k = 0; k < 3; ++k) {
    char occ[32], hm[32];
    std::snprintf(occ, sizeof occ, "frames/occupancy_%03d.yaml", k);
    std::snprintf(hm, sizeof hm, "frames/height_%03d.yaml", k);
    auto oa = read_occupancy_map((base / "vulkan" / occ).string());
    auto ob = read_occupancy_map((base / "reference" / occ).string());
    auto ha = read_height_map((base / "vulkan" / hm).string());
    auto hb = read_height_map((base / "reference" / hm).string());
    ASSERT_TRUE(oa.ok() && ob.ok() && ha.ok() && hb.ok()) << "frame " << k;
    ASSERT_EQ(oa->cells.size(), ob->cells.size());
    std::size_t same = 0;
    for (std::size_t c = 0; c < oa->cells.size(); ++c) same += oa->cells[c] == ob->cells[c];
    EXPECT_GE(double(same), 0.995 * double(oa->cells.size())) << "frame " << k;
    std::size_t both = 0, close = 0, known_same = 0;
    for (std::size_t c = 0; c < ha->height.size(); ++c) {
      const bool ka = std::isfinite(ha->height[c]), kb = std::isfinite(hb->height[c]);
      known_same += ka == kb;
      if (!ka || !kb) continue;
      ++both;
      close += std::abs(ha->height[c] - hb->height[c]) <= 0.001f;
    }
    std::printf("frame %d: occupancy %zu of %zu cells agree; heights %zu of %zu within 1 mm\n", k,
                same, oa->cells.size(), close, both);
    EXPECT_GT(both, 1000u) << "frame " << k;
    EXPECT_GE(double(close), 0.99 * double(both)) << "frame " << k;
    EXPECT_GE(double(known_same), 0.995 * double(ha->height.size())) << "frame " << k;
    // The plan made on this frame's maps.
    const auto& pa = runs[0]["log"][k]["plan"];
    const auto& pb = runs[1]["log"][k]["plan"];
    EXPECT_NEAR(pa["cost"].get<double>(), pb["cost"].get<double>(), 0.02 * pa["cost"].get<double>())
        << "frame " << k;
  }
  fs::remove_all(base);
}

// Paper 000's own range sensor in the loop: the SwissRanger-like ToF, its offset mask calibrated
// at set-up on a simulated wall, radial ranges with the flying-pixel filter. A short run maps
// heights within the depth path's 1 cm over what the ToF saw, and steps off obstacles.
TEST(DemoTof, ShortRunMapsWithTheCalibratedTof) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_demo_tof";
  fs::remove_all(dir);
  const auto [code, output] = test::run_stepmap(
      "demo --range-sensor tof --seed 1 --steps 12 --expansions 60000 --no-video --out " +
      dir.string());
  std::printf("%s", output.c_str());
  if (output.find("no Vulkan") != std::string::npos && !std::getenv("STEPMAP_REQUIRE_VULKAN"))
    GTEST_SKIP() << "no Vulkan device";
  ASSERT_TRUE(code == 0 || code == 1) << output;  // 1 (goal not met): the step limit, as intended
  std::ifstream in(dir / "footsteps.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["steps"].get<int>(), 12);
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  EXPECT_GT(j["height_cells"].get<int>(), 500);
  EXPECT_LE(j["height_rmse_all_frames_m"].get<double>(), 0.01);
  fs::remove_all(dir);
}

// Paper 000's own sensors the whole way: with the ToF the robot reaches the moving goal off
// obstacles on the seeds where the ToF's noisy floor once stopped it (docs/closed_loop.md, "The
// ToF in the loop"), within the step limit.
class DemoTofLoop : public ::testing::TestWithParam<int> {};

TEST_P(DemoTofLoop, ReachesTheMovingGoalWithTheTof) {
  const int seed = GetParam();
  const fs::path dir = fs::temp_directory_path() / ("stepmap_demo_tof_" + std::to_string(seed));
  fs::remove_all(dir);
  const auto [code, output] =
      test::run_stepmap("demo --range-sensor tof --seed " + std::to_string(seed) +
                        " --expansions 60000 --no-video --out " + dir.string());
  std::printf("%s", output.c_str());
  if (output.find("no Vulkan") != std::string::npos && !std::getenv("STEPMAP_REQUIRE_VULKAN"))
    GTEST_SKIP() << "no Vulkan device";
  ASSERT_EQ(code, 0) << output;
  std::ifstream in(dir / "footsteps.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["reached"].get<bool>());
  EXPECT_LE(j["steps"].get<int>(), 45);  // the depth camera's seeds take 32-34
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  EXPECT_LE(j["height_rmse_all_frames_m"].get<double>(), 0.01);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Seeds, DemoTofLoop, ::testing::Values(1, 2, 3));

// The distinct colours of a picture: a blank one has a handful.
std::size_t distinct_colours(const cv::Mat& bgr) {
  std::set<std::uint32_t> seen;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      seen.insert(std::uint32_t(p[2]) << 16 | std::uint32_t(p[1]) << 8 | p[0]);
    }
  return seen.size();
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The charts along the run: each PNG decodes to a picture that is not blank and is shown in
// report.md and report.html, and each decided cycle's log entry has the stages they stack.
// Without matplotlib the reports say why, and the test fails under CI and skips elsewhere.
void expect_charts(const fs::path& dir, const nlohmann::json& run, const std::string& output) {
  for (const auto& e : run["log"]) {
    if (!e.contains("plan")) continue;
    ASSERT_TRUE(e.contains("stage_ms")) << e;
    for (const char* stage : {"render", "localize", "maps", "plan"})
      EXPECT_TRUE(e["stage_ms"].contains(stage)) << stage << ": " << e;
  }
  const std::string md = slurp(dir / "report.md"), html = slurp(dir / "report.html");
  if (output.find("python3-matplotlib") != std::string::npos) {
    EXPECT_NE(md.find("No charts: "), std::string::npos) << "report.md says why: " << md;
    EXPECT_NE(html.find("No charts: "), std::string::npos) << "report.html says why";
    if (std::getenv("CI")) FAIL() << "matplotlib is missing where the charts are required";
    GTEST_SKIP() << "no matplotlib (Debian python3-matplotlib): charts not checked";
  }
  for (const std::string chart :
       {"charts_stages.png", "charts_plans.png", "charts_clearance.png"}) {
    SCOPED_TRACE(chart);
    EXPECT_NE(md.find("](" + chart + ")"), std::string::npos) << md;
    EXPECT_NE(html.find("src=\"" + chart + "\""), std::string::npos);
    const cv::Mat png = cv::imread((dir / chart).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(png.empty()) << "not a decodable PNG: " << output;
    EXPECT_GT(png.cols, 400);
    EXPECT_GT(png.rows, 200);
    EXPECT_GT(distinct_colours(png), 8u) << "a blank picture";
  }
}

// demo.mp4 is what a browser plays: H.264 ('avc1') in a 4:2:0 profile (Baseline 66, Main 77 or
// High 100; 4:2:2 and 4:4:4 profiles are not played by browsers), not MPEG-4 Part 2 ('mp4v').
// The same short run's charts along the run (expect_charts).
TEST(DemoVideo, IsH264ThatBrowsersPlay) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_demo_video";
  fs::remove_all(dir);
  const auto [code, output] =
      test::run_stepmap("demo --seed 1 --steps 3 --expansions 60000 --out " + dir.string());
  if (output.find("no Vulkan") != std::string::npos && !std::getenv("STEPMAP_REQUIRE_VULKAN"))
    GTEST_SKIP() << "no Vulkan device";
  ASSERT_TRUE(code == 0 || code == 1) << output;
  std::ifstream in(dir / "demo.mp4", std::ios::binary);
  ASSERT_TRUE(in) << "no demo.mp4: " << output;
  const std::string mp4((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(mp4.find("mp4v"), std::string::npos);
  ASSERT_NE(mp4.find("avc1"), std::string::npos);
  const std::size_t avcc = mp4.find("avcC");
  ASSERT_NE(avcc, std::string::npos);
  ASSERT_GT(mp4.size(), avcc + 8);
  const int profile = static_cast<unsigned char>(mp4[avcc + 5]);
  EXPECT_TRUE(profile == 66 || profile == 77 || profile == 100) << "profile " << profile;

  // Decoded back: as many frames as the run says it wrote, each the keyframes' size.
  std::ifstream json_in(dir / "footsteps.json");
  const nlohmann::json run = nlohmann::json::parse(json_in);
  const int frames = run["video_frames"].get<int>();
  EXPECT_GE(frames, 3);
  const cv::Mat keyframe = cv::imread((dir / "step_000.png").string());
  ASSERT_FALSE(keyframe.empty());
  cv::VideoCapture video((dir / "demo.mp4").string());
  ASSERT_TRUE(video.isOpened());
  int decoded = 0;
  for (cv::Mat frame; video.read(frame); ++decoded) {
    EXPECT_EQ(frame.cols, keyframe.cols + keyframe.cols % 2);
    EXPECT_EQ(frame.rows, keyframe.rows + keyframe.rows % 2);
  }
  EXPECT_EQ(decoded, frames);
  EXPECT_TRUE(fs::exists(dir / "report.html"));
  expect_charts(dir, run, output);
  fs::remove_all(dir);
}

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
        std::string("demo --out /proc/stepmap-demo"), std::string("demo --backend cuda"),
        std::string("demo --range-sensor lidar"), "demo --scene " + scene.string()}) {
    const auto [c, o] = test::run_stepmap(args);
    EXPECT_EQ(c, 2) << args << ": " << o;  // usage or bad input
    EXPECT_FALSE(o.empty()) << args;
  }
  fs::remove(scene);
}

}  // namespace
}  // namespace stepmap
