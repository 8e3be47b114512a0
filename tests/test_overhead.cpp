// Paper 001's footstep localization from an overhead camera: the parallax correction (eq. 5), the
// head markers found and identified on rendered frames, the feet from the leg chain, the frames
// refused with their reason, the correction file, the evaluation against the simulator's truth
// (`stepmap eval overhead`), and `stepmap localize overhead` on a simulated recording.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numbers>

#include "stepmap/core/calibration_file.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/overhead.h"
#include "stepmap/sim/overhead_trials.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/tests/cli.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

struct World {
  sim::Scene scene;
  RobotModel robot;
  localize::OverheadCamera camera;  // the simulator's own (exact) calibration
  sim::CameraRays rays;
};

const World& world() {
  static const World s = [] {
    World out;
    out.scene = *sim::load_scene("overhead");
    out.robot = *load_robot("nao");
    out.camera = {sim::overhead_camera_model(), sim::overhead_camera_pose(*out.scene.overhead)};
    out.rays = sim::make_camera_rays(out.camera.camera, 2);
    return out;
  }();
  return s;
}

sim::OverheadTrial trial(std::uint64_t seed, bool left, const Pose* T_world_cam = nullptr) {
  const World& s = world();
  auto t = sim::overhead_trial(s.scene, s.robot, s.rays,
                               T_world_cam ? *T_world_cam : s.camera.T_world_cam, seed, left);
  EXPECT_TRUE(t.ok()) << t.message();
  return *t;
}

Eigen::Vector2d project(const localize::OverheadCamera& c, const Eigen::Vector3d& world) {
  const Eigen::Vector3d p = c.T_world_cam.inverse() * world;
  double xd = 0, yd = 0;
  distort_normalized(c.camera.distortion, p.x() / p.z(), p.y() / p.z(), xd, yd);
  return {c.camera.fx * xd + c.camera.cx, c.camera.fy * yd + c.camera.cy};
}

TEST(Overhead, ParallaxCorrectionIsExactForATiltedCamera) {
  localize::OverheadCamera c = world().camera;
  c.T_world_cam =
      c.T_world_cam * Pose(Eigen::AngleAxisd(4 * kDeg, Eigen::Vector3d(1, 2, 0).normalized()));
  c.T_world_cam.translation() += Eigen::Vector3d(0.07, -0.12, 0.0);
  for (const Eigen::Vector3d& point :
       {Eigen::Vector3d(0.4, -0.3, 0.55), Eigen::Vector3d(-0.8, 0.6, 0.30),
        Eigen::Vector3d(0.0, 0.0, 1.2)}) {
    auto p4 = localize::floor_point(c, project(c, point));
    ASSERT_TRUE(p4.ok()) << p4.message();
    // Without eq. 5 the point lies where its ray meets the floor: farther out from C.
    const Eigen::Vector2d p = localize::parallax_corrected(c, *p4, point.z());
    EXPECT_LT((p - point.head<2>()).norm(), 1e-6) << point.transpose();
    const Eigen::Vector2d C = c.T_world_cam.translation().head<2>();
    EXPECT_GT((*p4 - C).norm(), (point.head<2>() - C).norm() - 1e-9);
  }
}

// On rendered frames (image noise, 2x2 rays per pixel), every marker is found and identified,
// and lies within 1.5 mm of its true floor position at the head's true height.
TEST(Overhead, MarkersFoundAndIdentifiedOnRenderedFrames) {
  const World& s = world();
  double worst_marker = 0, worst_head = 0, worst_yaw = 0;
  for (std::uint64_t seed = 40; seed < 46; ++seed) {
    const sim::OverheadTrial t = trial(seed, seed % 2 == 0);
    auto h =
        localize::locate_head(t.image, s.camera, s.robot.chain, t.T_world_head.translation().z());
    ASSERT_TRUE(h.ok()) << "seed " << seed << ": " << h.message();
    for (std::size_t k = 0; k < 3; ++k) {
      const Eigen::Vector3d truth = t.T_world_head * s.robot.chain.head_markers[k].centre;
      worst_marker = std::max(worst_marker, (h->floor[k] - truth.head<2>()).norm());
    }
    worst_head = std::max(
        worst_head, (Eigen::Vector2d(h->x, h->y) - t.T_world_head.translation().head<2>()).norm());
    worst_yaw =
        std::max(worst_yaw, std::abs(std::remainder(h->yaw - yaw_of(t.T_world_head), 2 * M_PI)));
  }
  std::printf("markers: worst %.2f mm; head %.2f mm, %.3f deg\n", worst_marker * 1000,
              worst_head * 1000, worst_yaw / kDeg);
  EXPECT_LT(worst_marker, 0.0015);
  EXPECT_LT(worst_head, 0.001);
  EXPECT_LT(worst_yaw, 0.3 * kDeg);
}

TEST(Overhead, FeetFromTheHeadThroughTheStandingChain) {
  const RobotModel& robot = world().robot;
  auto legs = localize::standing_posture(robot.chain, robot.stance_width);
  ASSERT_TRUE(legs.ok()) << legs.message();
  const double h = localize::head_height_over_support(robot.chain, (*legs)[0], true);
  EXPECT_NEAR(h, robot.chain.pelvis_height + robot.chain.pelvis_to_head.z(), 1e-9);
  Pose head = Pose(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  head.translation() = Eigen::Vector3d(0.3, -0.2, h);
  const localize::FootPoses feet =
      localize::feet_from_head(robot.chain, head, (*legs)[0], (*legs)[1]);
  const Eigen::Vector3d left = head.inverse() * feet.left.translation();
  const Eigen::Vector3d right = head.inverse() * feet.right.translation();
  EXPECT_NEAR(left.y(), robot.stance_width / 2, 1e-9);
  EXPECT_NEAR(right.y(), -robot.stance_width / 2, 1e-9);
  EXPECT_NEAR(left.x(), 0, 1e-9);
  EXPECT_NEAR(feet.left.translation().z(), 0, 1e-9);
  EXPECT_NEAR(feet.right.translation().z(), 0, 1e-9);
  EXPECT_NEAR(yaw_of(feet.left), 0.7, 1e-9);
}

void paint(ImageRGB8& image, const Eigen::Vector2d& centre, int radius, std::uint8_t grey) {
  for (int dv = -radius; dv <= radius; ++dv) {
    for (int du = -radius; du <= radius; ++du) {
      const long u = std::lround(centre.x()) + du, v = std::lround(centre.y()) + dv;
      if (u < 0 || v < 0 || u >= image.width || v >= image.height) continue;
      std::uint8_t* px = image.at(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v));
      px[0] = px[1] = px[2] = grey;
    }
  }
}

TEST(Overhead, BadFramesAreRefusedWithTheReason) {
  const World& s = world();
  const sim::OverheadTrial t = trial(50, true);
  const double h = t.T_world_head.translation().z();
  auto good = localize::locate_head(t.image, s.camera, s.robot.chain, h);
  ASSERT_TRUE(good.ok()) << good.message();
  auto expect_refused = [&](const ImageRGB8& image, const localize::OverheadCamera& camera,
                            double height, const char* reason) {
    auto r = localize::locate_head(image, camera, s.robot.chain, height);
    ASSERT_FALSE(r.ok()) << reason;
    EXPECT_NE(r.message().find(reason), std::string::npos) << r.message();
  };
  {  // No robot at all.
    ImageRGB8 empty = t.image;
    for (std::size_t i = 0; i < empty.pixels.size(); ++i) empty.pixels[i] = 150;
    expect_refused(empty, s.camera, h, "no head markers");
  }
  {  // One marker covered: two left.
    ImageRGB8 two = t.image;
    paint(two, good->pixel[1], 7, 160);
    expect_refused(two, s.camera, h, "only 2");
  }
  {  // A second head's worth of markers elsewhere: two ways to match.
    ImageRGB8 twice = t.image;
    const Eigen::Vector2d shift(-150, 90);
    for (std::uint32_t v = 0; v < twice.height; ++v) {
      for (std::uint32_t u = 0; u < twice.width; ++u) {
        const Eigen::Vector2d from = Eigen::Vector2d(u, v) - shift;
        bool inside = false;
        for (const Eigen::Vector2d& p : good->pixel) inside = inside || (from - p).norm() < 8;
        if (!inside || from.x() < 0 || from.y() < 0 || from.x() >= twice.width ||
            from.y() >= twice.height)
          continue;
        std::copy_n(
            t.image.at(static_cast<std::uint32_t>(from.x()), static_cast<std::uint32_t>(from.y())),
            3, twice.at(u, v));
      }
    }
    expect_refused(twice, s.camera, h, "ambiguous");
  }
  {  // A dark speck or two of clutter does not confuse it.
    ImageRGB8 clutter = t.image;
    paint(clutter, good->pixel[0] + Eigen::Vector2d(-120, 40), 3, 20);
    paint(clutter, good->pixel[0] + Eigen::Vector2d(90, -60), 2, 20);
    auto r = localize::locate_head(clutter, s.camera, s.robot.chain, h);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_NEAR(r->x, good->x, 1e-9);
  }
  {  // The head at the image's left edge: a marker is cut.
    const Eigen::Vector2d pixel = project(s.camera, t.T_world_head.translation());
    Pose shifted = s.camera.T_world_cam;
    // Camera x is world x here (looking down, yaw 0): move the camera so the head's centre lands
    // on column 2.
    shifted.translation().x() +=
        (pixel.x() - 2.0) / s.camera.camera.fx * (shifted.translation().z() - h);
    const sim::OverheadTrial edge = trial(50, true, &shifted);
    localize::OverheadCamera camera = s.camera;
    camera.T_world_cam = shifted;
    expect_refused(edge.image, camera, h, "cut by the image edge");
  }
  {  // Wrong size, impossible head height, a camera that does not look down.
    ImageRGB8 small(320, 240);
    expect_refused(small, s.camera, h, "calibration");
    expect_refused(t.image, s.camera, 3.5, "head height");
    localize::OverheadCamera up = s.camera;
    up.T_world_cam.linear() = Eigen::Matrix3d::Identity();
    expect_refused(t.image, up, h, "does not point down");
  }
  {  // Encoder angles that are not angles.
    std::array<LegAngles, 2> legs = t.encoders;
    legs[1][3] = std::nan("");
    auto r = localize::localize_stance(t.image, s.camera, s.robot.chain, legs, true);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("joint angle"), std::string::npos) << r.message();
  }
}

TEST(Overhead, CorrectionFileRoundTripsAndRefusesCorruptFiles) {
  localize::FootCorrection c;
  for (std::size_t s = 0; s < 2; ++s) {
    c.trials[s] = 15;
    for (std::size_t f = 0; f < 2; ++f)
      c.offset[s][f] = Eigen::Vector3d(0.001 * (s + 1), -0.002 * (f + 1), 0.003 * (s + f));
  }
  const fs::path dir = fs::temp_directory_path() / "stepmap_overhead_correction";
  fs::create_directories(dir);
  const std::string path = (dir / "correction.yaml").string();
  ASSERT_TRUE(localize::write_foot_correction(path, c).ok());
  auto back = localize::read_foot_correction(path);
  ASSERT_TRUE(back.ok()) << back.message();
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_EQ(back->trials[s], 15u);
    for (std::size_t f = 0; f < 2; ++f)
      EXPECT_LT((back->offset[s][f] - c.offset[s][f]).norm(), 1e-9);
  }
  std::ofstream(dir / "bad.yaml") << "left_support: {trials: 3, left_foot: [0.1, 0.2]}\n";
  auto bad = localize::read_foot_correction((dir / "bad.yaml").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("left_foot"), std::string::npos) << bad.message();
  std::ofstream(dir / "broken.yaml") << "left_support: [\n";
  EXPECT_FALSE(localize::read_foot_correction((dir / "broken.yaml").string()).ok());
  EXPECT_FALSE(localize::read_foot_correction((dir / "missing.yaml").string()).ok());
  // Too few calibration trials for one support foot.
  std::vector<localize::CorrectionSample> samples(4);
  EXPECT_FALSE(localize::fit_foot_correction(samples).ok());
  fs::remove_all(dir);
}

// Paper 001's evaluation at its set-up: the camera calibrated by Zhang's method and the floor
// pose from rendered boards, the compliance correction calibrated on seeds 1001-1030, 15 trials
// per support foot scored against the simulator's true feet. Goal: at most 5 mm mean.
TEST(OverheadEval, FootErrorWithinFiveMillimetres) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_eval_overhead";
  fs::create_directories(dir);
  const auto [code, output] =
      test::run_stepmap("eval overhead --json " + (dir / "e.json").string());
  std::printf("%s", output.c_str());
  ASSERT_EQ(code, 0) << output;
  std::ifstream in(dir / "e.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto& table = j["table"];
  ASSERT_EQ(table.size(), 3u);
  for (const char* support : {"left_support", "right_support"}) {
    EXPECT_EQ(table[0][support]["trials"].get<int>(), 15);
    const double full = table[0][support]["foot_mm_mean"].get<double>();
    const double no_compliance = table[1][support]["foot_mm_mean"].get<double>();
    const double no_parallax = table[2][support]["foot_mm_mean"].get<double>();
    EXPECT_LT(full, 5.0) << support;
    EXPECT_LT(full, no_compliance) << support;  // the correction helps
    EXPECT_GT(no_parallax, 20.0) << support;    // without eq. 5, centimetres off
  }
  EXPECT_LT(table[0]["heading_deg_mean"].get<double>(), 0.5);
  fs::remove_all(dir);
}

// `stepmap localize overhead` on a simulated recording: every frame's feet, from the overhead
// image and robot.csv at the frame's stamp, against the recorded true feet.
TEST(OverheadCli, LocalizesTheFeetOfARecording) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_localize_overhead";
  fs::remove_all(dir);
  const auto [code, output] =
      test::run_stepmap("sim --scene overhead --frames 12 --seed 3 --out " + dir.string());
  ASSERT_EQ(code, 0) << output;
  auto frames = read_frames_csv((dir / "overhead" / "frames.csv").string());
  ASSERT_TRUE(frames.ok()) << frames.message();
  auto left = read_tum_trajectory((dir / "truth" / "left_foot.txt").string());
  auto right = read_tum_trajectory((dir / "truth" / "right_foot.txt").string());
  ASSERT_TRUE(left.ok() && right.ok());
  std::ifstream clocks_in(dir / "truth" / "clocks.json");
  const double offset =
      nlohmann::json::parse(clocks_in)["sensors"]["overhead"]["clock_offset_s"].get<double>();
  auto truth_at = [](const std::vector<StampedPoseEntry>& poses, double t) {
    const auto it = std::min_element(poses.begin(), poses.end(), [t](const auto& a, const auto& b) {
      return std::abs(a.t - t) < std::abs(b.t - t);
    });
    return it->pose.translation();
  };
  double worst = 0;
  for (const FrameEntry& f : *frames) {
    // The robot's clock is not the camera's; the stamp is within a few ms of it, which at the
    // NAO's 0.1 m/s is under a millimetre.
    char time[32];
    std::snprintf(time, sizeof time, "%.6f", std::max(0.0, f.t));
    const auto [c, out] =
        test::run_stepmap("localize overhead --image " + (dir / "overhead" / f.files[0]).string() +
                          " --calib " + (dir / "overhead.yaml").string() + " --robot-log " +
                          (dir / "robot.csv").string() + " --time " + time);
    ASSERT_EQ(c, 0) << out;
    const nlohmann::json j = nlohmann::json::parse(out);
    const double t = f.t - offset;  // scoring only: the true time of the frame
    const Eigen::Vector3d l = truth_at(*left, t), r = truth_at(*right, t);
    worst = std::max(worst, std::hypot(j["left_foot"]["x"].get<double>() - l.x(),
                                       j["left_foot"]["y"].get<double>() - l.y()));
    worst = std::max(worst, std::hypot(j["right_foot"]["x"].get<double>() - r.x(),
                                       j["right_foot"]["y"].get<double>() - r.y()));
  }
  std::printf("localize overhead over %zu frames: worst foot %.2f mm\n", frames->size(),
              worst * 1000);
  EXPECT_LT(worst, 0.005);

  // The world from above on one frame: the red ball (the target) from the colour image, and the
  // obstacle map from the depth image, against the scene's true objects.
  {
    const std::string frame = (*frames)[1].files[0];
    const std::string map = (dir / "obstacles.yaml").string();
    const auto [c, out] = test::run_stepmap(
        "localize overhead --image " + (dir / "overhead" / frame).string() + " --calib " +
        (dir / "overhead.yaml").string() + " --robot-log " + (dir / "robot.csv").string() +
        " --time " + std::to_string(std::max(0.0, (*frames)[1].t)) + " --depth " +
        (dir / "overhead_depth" / frame).string() + " --depth-calib " +
        (dir / "overhead_depth.yaml").string() + " --grid -1,-1,2,2,0.02 --map-out " + map);
    ASSERT_EQ(c, 0) << out;
    const nlohmann::json j = nlohmann::json::parse(out);
    const sim::Scene& scene = world().scene;
    const sim::SceneObject* ball = nullptr;
    const sim::SceneObject* box = nullptr;
    for (const auto& o : scene.objects) (o.name == "ball" ? ball : box) = &o;
    ASSERT_TRUE(ball && box);
    const double target_error = std::hypot(j["target"]["x"].get<double>() - ball->x,
                                           j["target"]["y"].get<double>() - ball->y);
    auto grid = read_occupancy_map(map);
    ASSERT_TRUE(grid.ok()) << grid.message();
    // Cells by where they are: inside the box's or the ball's footprint, on their one-cell rim
    // (edges are partly covered), or elsewhere (where the robot is, among others).
    std::size_t box_cells = 0, box_occupied = 0, stray = 0;
    const Eigen::Vector3d size = box->parts[0].size;
    for (std::uint32_t jj = 0; jj < grid->grid.height; ++jj) {
      for (std::uint32_t i = 0; i < grid->grid.width; ++i) {
        const double x = grid->grid.x0 + (i + 0.5) * grid->grid.resolution;
        const double y = grid->grid.y0 + (jj + 0.5) * grid->grid.resolution;
        const double dx = std::abs(x - box->x) - size.x() / 2,
                     dy = std::abs(y - box->y) - size.y() / 2;
        const double db = std::hypot(x - ball->x, y - ball->y) - 0.05;
        const bool occupied = grid->cells[grid->grid.index(i, jj)] == kOccOccupied;
        if (dx < 0 && dy < 0) {
          ++box_cells;
          box_occupied += occupied;
        } else if (occupied && std::max(dx, dy) > grid->grid.resolution &&
                   db > grid->grid.resolution) {
          ++stray;
        }
      }
    }
    std::printf(
        "world from above: target %.2f mm off; box %zu of %zu cells occupied; %zu stray "
        "occupied cells\n",
        target_error * 1000, box_occupied, box_cells, stray);
    EXPECT_LT(target_error, 0.005);
    EXPECT_GE(box_occupied, box_cells * 95 / 100);
    EXPECT_EQ(stray, 0u);  // the robot's own body is not an obstacle
  }

  // A calibration without a floor pose, and a missing image: clear errors, non-zero exits.
  auto calibration = read_calibration((dir / "overhead.yaml").string());
  ASSERT_TRUE(calibration.ok());
  calibration->T_world_cam.reset();
  ASSERT_TRUE(write_calibration((dir / "no_floor.yaml").string(), *calibration).ok());
  const std::string image = (dir / "overhead" / (*frames)[0].files[0]).string();
  const auto [c1, o1] = test::run_stepmap("localize overhead --image " + image + " --calib " +
                                          (dir / "no_floor.yaml").string());
  EXPECT_EQ(c1, 2) << o1;  // bad input
  EXPECT_NE(o1.find("floor pose"), std::string::npos) << o1;
  const auto [c2, o2] =
      test::run_stepmap("localize overhead --image " + (dir / "nope.png").string() + " --calib " +
                        (dir / "overhead.yaml").string());
  EXPECT_EQ(c2, 2) << o2;  // an unreadable input file
  EXPECT_NE(o2.find("nope.png"), std::string::npos) << o2;
  fs::remove_all(dir);
}

// `stepmap run overhead`, paper 001's Fig. 13: the NAO reaches the ball after it moves and after
// the box is put onto its path, never stepping on an obstacle, replanning at every transition
// from its localized stance (mostly reusing the previous plan), with feet localized within 5 mm
// of the truth. On an expansion budget instead of the wall-clock deadline, so that the run is the
// same under any load (a busy 2-core machine running two suites at once).
TEST(RunOverhead, ReachesTheMovedBallAroundTheMovedBox) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_run_overhead";
  fs::remove_all(dir);
  const auto [code, output] =
      test::run_stepmap("run overhead --seed 2 --expansions 20000 --out " + dir.string());
  std::printf("%s", output.c_str());
  ASSERT_EQ(code, 0) << output;
  std::ifstream in(dir / "run.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["reached"].get<bool>());
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.01);
  // The folder's page: the figures of run.json and the keyframes beside it.
  std::ifstream page_in(dir / "index.html");
  const std::string page((std::istreambuf_iterator<char>(page_in)), {});
  EXPECT_NE(page.find("<td>min_clearance_m</td>"), std::string::npos);
  EXPECT_NE(page.find("src=\"step_000.png\""), std::string::npos);
  // The charts along the run beside them, or why they are missing (test_run_charts draws them).
  for (const char* chart : {"charts_stages.png", "charts_plans.png", "charts_clearance.png"}) {
    EXPECT_TRUE(page.find(std::string("src=\"") + chart + "\"") != std::string::npos ||
                page.find("charts are missing") != std::string::npos ||
                page.find("No charts") != std::string::npos)
        << chart;
  }
  // Each replanning cycle's stages, timed for those charts.
  for (const auto& e : j["log"]) {
    if (!e.contains("plan")) continue;
    ASSERT_TRUE(e.contains("stage_ms")) << e;
    for (const char* stage : {"render", "localize", "maps", "plan"})
      EXPECT_TRUE(e["stage_ms"].contains(stage)) << stage << ": " << e;
  }
  const int steps = j["steps"].get<int>();
  EXPECT_GT(steps, 20);
  // One replan per step taken (and one at the end that finds the robot at the goal), most of
  // them keeping part of the previous plan.
  EXPECT_GE(j["replans"].get<int>(), steps);
  EXPECT_GT(j["replans_with_reuse"].get<int>(), steps / 2);
  EXPECT_LT(j["foot_error_mm_mean"].get<double>(), 5.0);
  EXPECT_LT(j["final_ball_distance_m"].get<double>(), 0.35);
  bool ball_moved = false, box_moved = false;
  for (const auto& e : j["log"]) {
    if (!e.contains("event")) continue;
    const std::string ev = e["event"].get<std::string>();
    ball_moved = ball_moved || ev.find("ball") != std::string::npos;
    box_moved = box_moved || ev.find("box") != std::string::npos;
  }
  EXPECT_TRUE(ball_moved);
  EXPECT_TRUE(box_moved);
  EXPECT_TRUE(fs::exists(dir / "step_000.png"));
  // An unwritable output folder: a clear error before any work.
  const auto [c2, o2] = test::run_stepmap("run overhead --out /proc/stepmap-nope");
  EXPECT_EQ(c2, 2) << o2;  // an unwritable output folder, found before any work
  EXPECT_NE(o2.find("cannot write"), std::string::npos) << o2;
  fs::remove_all(dir);
}

// With a budget of expansions instead of the wall-clock deadline, two runs of the loop are the
// same step for step but for the timings: what a change to the closed loop is checked against.
TEST(RunOverheadBudget, TwoRunsAreTheSame) {
  std::string logs[2];
  for (int r = 0; r < 2; ++r) {
    const fs::path dir =
        fs::temp_directory_path() / ("stepmap_run_overhead_budget_" + std::to_string(r));
    fs::remove_all(dir);
    const auto [code, output] = test::run_stepmap(
        "run overhead --seed 1 --max-steps 6 --true-calibration --expansions 20000 --out " +
        dir.string());
    ASSERT_TRUE(code == 0 || code == 1) << output;  // 1: the ball not reached in 6 steps
    std::ifstream in(dir / "run.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    ASSERT_EQ(j["steps"].get<int>(), 6);
    EXPECT_EQ(j["deadline_overruns"].get<int>(), 0);
    nlohmann::json steps = nlohmann::json::array();
    for (const auto& e : j["log"]) {
      nlohmann::json kept = e;
      if (kept.contains("plan")) kept["plan"].erase("time_ms");
      kept.erase("stage_ms");  // wall times
      steps.push_back(kept);
    }
    logs[r] = steps.dump();
    fs::remove_all(dir);
  }
  EXPECT_EQ(logs[0], logs[1]);
}

}  // namespace
}  // namespace stepmap
