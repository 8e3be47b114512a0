// `stepmap segment learn` and `stepmap map camera` end to end on the simulator's walking robot in
// `lab`: colour classes learnt from labelled pixels of a few head-camera frames (the labels are
// the simulator's: which pixels see which patch), then the whole recording mapped on the Vulkan
// device and scored against the simulator's truth files (the seen-floor masks, the coloured-patch
// layer, the objects), with the bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stepmap/core/calibration_file.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/recording.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"
#include "stepmap/sim/tracer.h"
#include "stepmap/tests/cli.h"
#include "stepmap/tests/grid_masks.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;
using test::run_stepmap;

struct CameraScore {
  std::size_t scored = 0, mapped = 0;
  double coverage = 0, iou = 0;
};

// Over the floor the simulator says the camera saw, leaving out cells within 10 cm of a solid
// obstacle (the warp smears what stands off the floor): the share the mosaic mapped, and the
// obstacle mask's IoU against the coloured-patch truth.
CameraScore score(const fs::path& rec, const fs::path& map, const GridSpec& grid) {
  CameraScore s;
  std::vector<std::uint8_t> seen(grid.cell_count(), 0);
  for (const auto& entry : fs::directory_iterator(rec / "truth" / "head_camera")) {
    if (entry.path().filename().string().rfind("seen_", 0) != 0) continue;
    const auto m = test::read_grid_png(entry.path(), grid);
    for (std::size_t c = 0; c < m.size(); ++c) seen[c] |= m[c];
  }
  auto patches = read_occupancy_map((rec / "truth" / "floor_patches.yaml").string());
  auto solid = read_occupancy_map((rec / "truth" / "floor_solid.yaml").string());
  EXPECT_TRUE(patches.ok() && solid.ok());
  if (!patches || !solid) return s;
  cv::Mat solid_mask(static_cast<int>(grid.height), static_cast<int>(grid.width), CV_8UC1);
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    solid_mask.data[c] = solid->cells[c] == kOccOccupied ? 255 : 0;
  }
  const int r = static_cast<int>(std::lround(0.10 / grid.resolution));
  cv::Mat near_solid;
  cv::dilate(solid_mask, near_solid,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  const cv::Mat mosaic = cv::imread((map / "mosaic.png").string(), cv::IMREAD_COLOR);
  const auto obstacles = test::read_grid_png(map / "obstacles.png", grid);
  EXPECT_FALSE(mosaic.empty() || obstacles.empty());
  if (mosaic.empty() || obstacles.empty()) return s;
  std::size_t both = 0, either = 0;
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const std::size_t c = grid.index(i, j);
      if (!seen[c] || near_solid.data[c]) continue;
      ++s.scored;
      // mosaic_to_image draws never-seen cells in grey 64.
      const cv::Vec3b px =
          mosaic.at<cv::Vec3b>(static_cast<int>(grid.height - 1 - j), static_cast<int>(i));
      const bool mapped = !(px[0] == 64 && px[1] == 64 && px[2] == 64);
      s.mapped += mapped;
      const bool truth = patches->cells[c] == kOccOccupied;
      both += truth && obstacles[c];
      either += truth || obstacles[c];
    }
  }
  std::printf(
      "obstacle cells: %zu both, %zu truth only, %zu map only\n", both,
      [&] {
        std::size_t n = 0;
        for (std::size_t c = 0; c < obstacles.size(); ++c)
          n += seen[c] && !near_solid.data[c] && patches->cells[c] == kOccOccupied && !obstacles[c];
        return n;
      }(),
      [&] {
        std::size_t n = 0;
        for (std::size_t c = 0; c < obstacles.size(); ++c)
          n += seen[c] && !near_solid.data[c] && patches->cells[c] != kOccOccupied && obstacles[c];
        return n;
      }());
  s.coverage = s.scored ? static_cast<double>(s.mapped) / s.scored : 0;
  s.iou = either ? static_cast<double>(both) / either : 0;
  return s;
}

// Class samples: for each coloured patch, the pixels of a few frames that see only it (the
// simulator traces which object each pixel's rays hit), eroded by 2 px off its edges.
void write_samples(const fs::path& rec, const fs::path& dir, std::vector<std::string>& args,
                   const std::string& scene_name = "lab") {
  auto scene = sim::load_scene(scene_name);
  ASSERT_TRUE(scene.ok());
  auto calibration = read_calibration((rec / "head_camera.yaml").string());
  ASSERT_TRUE(calibration.ok());
  auto poses = read_tum_trajectory((rec / "truth" / "head_camera.txt").string());
  auto frames = read_frames_csv((rec / "head_camera" / "frames.csv").string());
  ASSERT_TRUE(poses.ok() && frames.ok());
  const sim::CameraRays rays = sim::make_camera_rays(calibration->camera, 1);
  const double rate = 15.0;
  for (std::size_t k : {0u, 15u, 30u, 45u}) {
    if (k >= frames->size()) continue;
    auto traced = sim::TracedScene::build(*scene, k / rate);
    ASSERT_TRUE(traced.ok());
    const Pose& T = (*poses)[k].pose;
    for (std::size_t o = 0; o < scene->objects.size(); ++o) {
      if (!scene->objects[o].planar()) continue;
      const auto m = sim::object_pixels(*traced, rays, T, static_cast<int>(o));
      cv::Mat mask(static_cast<int>(calibration->camera.height),
                   static_cast<int>(calibration->camera.width), CV_8UC1);
      for (std::size_t i = 0; i < m.size(); ++i) mask.data[i] = m[i] ? 255 : 0;
      cv::erode(mask, mask, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
      if (cv::countNonZero(mask) < 50) continue;
      const fs::path file = dir / (scene->objects[o].name + "_" + std::to_string(k) + ".png");
      cv::imwrite(file.string(), mask);
      args.push_back((rec / "head_camera" / (*frames)[k].files[0]).string() + ":" + file.string() +
                     ":" + scene->objects[o].name);
    }
  }
}

TEST(MapCamera, SimulatedLabAgainstTruth) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_map_camera_lab";
  fs::remove_all(dir);
  fs::create_directories(dir / "samples");
  const fs::path rec = dir / "rec";
  auto [status, output] = run_stepmap("sim --scene lab --frames 60 --seed 8 --out " + rec.string());
  ASSERT_EQ(status, 0) << output;
  std::vector<std::string> samples;
  write_samples(rec, dir / "samples", samples);
  ASSERT_GE(samples.size(), 4u);
  std::string learn = "segment learn --margin 8 --out " + (dir / "classes.yaml").string();
  for (const auto& s : samples) learn += " --sample " + s;
  std::tie(status, output) = run_stepmap(learn);
  ASSERT_EQ(status, 0) << output;
  std::printf("%s", output.c_str());

  std::ifstream clocks_file(rec / "truth" / "clocks.json");
  const auto clocks = nlohmann::json::parse(clocks_file);
  const double offset = clocks["sensors"]["head_camera"]["sensor_to_mocap_offset_s"].get<double>();
  char offset_text[32];
  std::snprintf(offset_text, sizeof offset_text, "%.6f", offset);
  const fs::path map = dir / "map";
  std::tie(status, output) = run_stepmap(
      "map camera --recording " + rec.string() + " --classes " + (dir / "classes.yaml").string() +
      " --time-offset " + offset_text + " --grid=-2,-2,4,4,0.01 --out " + map.string());
  if (status != 0 && output.find("mesa-vulkan-drivers") != std::string::npos &&
      !std::getenv("STEPMAP_REQUIRE_VULKAN")) {
    GTEST_SKIP() << "SKIPPED (no Vulkan device): " << output;
  }
  ASSERT_EQ(status, 0) << output;
  std::printf("%s", output.c_str());
  const GridSpec grid = *grid_from_extent(-2, -2, 4, 4, 0.01);
  const CameraScore s = score(rec, map, grid);
  std::printf("camera path: %zu cells scored, %.1f %% mapped, obstacle IoU %.4f\n", s.scored,
              100 * s.coverage, s.iou);
  EXPECT_GT(s.scored, 20000u);
  EXPECT_GE(s.coverage, 0.95);
  EXPECT_GE(s.iou, 0.95);
  if (HasFailure()) std::printf("kept %s for inspection\n", dir.c_str());
  // Each patch seen whole: its blob's centroid within 1 cm, orientation within 2 degrees.
  std::ifstream objects_file(rec / "truth" / "objects.json");
  const auto objects = nlohmann::json::parse(objects_file);
  std::ifstream blobs_file(map / "blobs.json");
  const auto blobs = nlohmann::json::parse(blobs_file);
  std::size_t matched = 0;
  for (const auto& object : objects) {
    if (!object["planar"].get<bool>()) continue;
    const double x = object["x"].get<double>(), y = object["y"].get<double>();
    const nlohmann::json* best = nullptr;
    double best_d = 1e9;
    for (const auto& b : blobs) {
      const double d =
          std::hypot(b["centroid"][0].get<double>() - x, b["centroid"][1].get<double>() - y);
      if (d < best_d) {
        best_d = d;
        best = &b;
      }
    }
    ASSERT_NE(best, nullptr);
    const double area = (*best)["area_m2"].get<double>(), truth_area = object["area"].get<double>();
    // A rectangle's orientation is defined modulo 180 degrees, a square's (equal axes: its
    // moments have no major axis) modulo 90.
    const bool square =
        std::abs(object["major_axis"].get<double>() - object["minor_axis"].get<double>()) < 1e-9;
    const double period = square ? std::numbers::pi / 2 : std::numbers::pi;
    double dtheta = (*best)["orientation_rad"].get<double>() - object["orientation"].get<double>();
    while (dtheta > period / 2) dtheta -= period;
    while (dtheta < -period / 2) dtheta += period;
    std::printf(
        "%s: blob %s at %.4f m, area %.4f (%.4f), axes %.3f x %.3f (%.3f x %.3f), "
        "orientation off %.2f deg\n",
        object["name"].get<std::string>().c_str(), (*best)["class"].get<std::string>().c_str(),
        best_d, area, truth_area, (*best)["major_axis_m"].get<double>(),
        (*best)["minor_axis_m"].get<double>(), object["major_axis"].get<double>(),
        object["minor_axis"].get<double>(), dtheta * 180 / std::numbers::pi);
    if (std::abs(area - truth_area) > 0.1 * truth_area) continue;  // not seen whole
    ++matched;
    EXPECT_LT(best_d, 0.01) << object["name"];
    EXPECT_LT(std::abs(dtheta), 2 * std::numbers::pi / 180) << object["name"];
  }
  EXPECT_GE(matched, 2u);
  // The same recording with the clock offset left 10 ms off (paper 000, section VI: what an
  // uncompensated offset costs): reported.
  {
    std::snprintf(offset_text, sizeof offset_text, "%.6f", offset - 0.010);
    const fs::path off_map = dir / "map_10ms";
    auto [off_status, off_output] = run_stepmap(
        "map camera --recording " + rec.string() + " --classes " + (dir / "classes.yaml").string() +
        " --time-offset " + offset_text + " --grid=-2,-2,4,4,0.01 --out " + off_map.string());
    ASSERT_EQ(off_status, 0) << off_output;
    const CameraScore off = score(rec, off_map, grid);
    std::printf("with the clock offset 10 ms off: %.1f %% mapped, obstacle IoU %.4f\n",
                100 * off.coverage, off.iou);
  }
  // The offset estimated from the frames themselves (searched over 0 +- 100 ms, the truth not
  // given): within one mocap frame (1/240 s) of the simulator's, and the bounds met with it.
  {
    const fs::path auto_map = dir / "map_auto";
    auto [auto_status, auto_output] = run_stepmap(
        "map camera --recording " + rec.string() + " --classes " + (dir / "classes.yaml").string() +
        " --time-offset auto --grid=-2,-2,4,4,0.01 --out " + auto_map.string());
    ASSERT_EQ(auto_status, 0) << auto_output;
    std::printf("%s", auto_output.c_str());
    std::ifstream estimate_file(auto_map / "clock_offset.json");
    const auto estimate = nlohmann::json::parse(estimate_file);
    const double estimated = estimate["sensor_to_mocap_offset_s"].get<double>();
    const double sigma = estimate["sigma_s"].get<double>();
    std::printf("clock offset: estimated %.2f ms +- %.2f ms, truth %.2f ms\n", 1e3 * estimated,
                1e3 * sigma, 1e3 * offset);
    EXPECT_LT(std::abs(estimated - offset), 1.0 / 240);
    EXPECT_LT(sigma, 1.0 / 240);
    const CameraScore with_auto = score(rec, auto_map, grid);
    std::printf("with the estimated offset: %.1f %% mapped, obstacle IoU %.4f\n",
                100 * with_auto.coverage, with_auto.iou);
    EXPECT_GE(with_auto.coverage, 0.95);
    EXPECT_GE(with_auto.iou, 0.95);
  }
  // The occupancy grid came with it, in map_server form.
  auto occupancy = read_occupancy_map((map / "occupancy.yaml").string());
  ASSERT_TRUE(occupancy.ok()) << occupancy.message();
  EXPECT_TRUE(fs::exists(map / "occupancy.png") && fs::exists(map / "index.html"));
  if (!HasFailure()) fs::remove_all(dir);
}

// Bad input: a missing or unreadable thresholds file stops before any work; a frame of the wrong
// size or a truncated file is skipped with its reason and the others are mapped; a mounting that
// puts the camera below the floor skips every frame and says so.
TEST(MapCamera, BadInputIsReportedAndSkipped) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_map_camera_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path rec = dir / "rec";
  auto [status, output] = run_stepmap("sim --scene lab --frames 8 --seed 3 --out " + rec.string());
  ASSERT_EQ(status, 0) << output;
  {
    std::ofstream classes(dir / "classes.yaml");
    classes << "classes:\n  - {name: red, y: [60, 110], u: [90, 140], v: [190, 255]}\n";
  }
  std::ifstream clocks_file(rec / "truth" / "clocks.json");
  const auto clocks = nlohmann::json::parse(clocks_file);
  char offset[32];
  std::snprintf(offset, sizeof offset, "%.6f",
                clocks["sensors"]["head_camera"]["sensor_to_mocap_offset_s"].get<double>());
  const std::string base = "map camera --recording " + rec.string() + " --time-offset " + offset +
                           " --out " + (dir / "map").string();
  std::tie(status, output) = run_stepmap(base);
  EXPECT_EQ(status, 2);
  EXPECT_NE(output.find("--classes"), std::string::npos) << output;
  std::tie(status, output) = run_stepmap(base + " --classes " + (dir / "none.yaml").string());
  EXPECT_EQ(status, 2);
  EXPECT_NE(output.find("none.yaml"), std::string::npos) << output;
  // A clock offset that is neither seconds nor auto; an auto search of no width; an automatic
  // estimate from 8 frames (half a second), too few for its frame pairs (up to 0.8 s apart):
  // each a clear error before any frame is mapped.
  const std::string with_classes = "map camera --recording " + rec.string() + " --classes " +
                                   (dir / "classes.yaml").string() + " --out " +
                                   (dir / "map").string();
  std::tie(status, output) = run_stepmap(with_classes + " --time-offset soon");
  EXPECT_EQ(status, 2);
  EXPECT_NE(output.find("'soon' is neither seconds nor auto"), std::string::npos) << output;
  std::tie(status, output) =
      run_stepmap(with_classes + " --time-offset auto --time-offset-range 0");
  EXPECT_EQ(status, 2);
  EXPECT_NE(output.find("--time-offset-range"), std::string::npos) << output;
  std::tie(status, output) = run_stepmap(with_classes + " --time-offset auto");
  EXPECT_EQ(status, 1);  // ran, but the estimate was not found
  EXPECT_NE(output.find("--time-offset auto: "), std::string::npos) << output;
  EXPECT_EQ(output.find("frames mapped"), std::string::npos) << output;
  // Frame 2 at the wrong size, frame 3 cut short.
  cv::imwrite((rec / "head_camera" / "000002.png").string(),
              cv::Mat(240, 320, CV_8UC3, cv::Scalar(9)));
  fs::resize_file(rec / "head_camera" / "000003.png", 100);
  std::tie(status, output) = run_stepmap(base + " --classes " + (dir / "classes.yaml").string());
  if (status != 0 && output.find("mesa-vulkan-drivers") != std::string::npos &&
      !std::getenv("STEPMAP_REQUIRE_VULKAN")) {
    GTEST_SKIP() << "SKIPPED (no Vulkan device): " << output;
  }
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("frame 2: image is 320x240"), std::string::npos) << output;
  EXPECT_NE(output.find("frame 3:"), std::string::npos) << output;
  EXPECT_NE(output.find("6 frames mapped, 2 skipped"), std::string::npos) << output;
  // The camera mounted 3 m under its body: below the floor in every frame.
  std::string bodies;
  {
    std::ifstream in(rec / "bodies.yaml");
    bodies.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto at = bodies.find("head_camera_body");
  ASSERT_NE(at, std::string::npos);
  const auto t = bodies.find("translation: [", at);
  ASSERT_NE(t, std::string::npos);
  const auto end = bodies.find(']', t);
  bodies.replace(t, end - t + 1, "translation: [0, 0, -3]");
  std::ofstream(rec / "bodies.yaml") << bodies;
  fs::remove_all(dir / "map");
  std::tie(status, output) = run_stepmap(base + " --classes " + (dir / "classes.yaml").string());
  EXPECT_EQ(status, 2) << output;  // bad input: every frame skipped, and said why
  EXPECT_NE(output.find("not above the floor"), std::string::npos) << output;
  EXPECT_NE(output.find("no frame could be mapped"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir / "map")) << "a run that exits 2 leaves no output folder";
  fs::remove_all(dir);
}

// A moving obstacle (lab-dynamic's crossing patch, which slides across the room) leaves no trace
// where it was once that floor is seen again: seen cells are overwritten. Checked against the
// patch's path in the simulator's objects file.
TEST(MapCamera, MovedObstacleDisappearsFromWhereItWas) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_map_camera_dynamic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path rec = dir / "rec";
  auto [status, output] =
      run_stepmap("sim --scene lab-dynamic --frames 60 --seed 5 --out " + rec.string());
  ASSERT_EQ(status, 0) << output;
  fs::create_directories(dir / "samples");
  std::vector<std::string> samples;
  write_samples(rec, dir / "samples", samples, "lab-dynamic");
  std::string learn = "segment learn --margin 8 --out " + (dir / "classes.yaml").string();
  for (const auto& sample : samples) learn += " --sample " + sample;
  std::tie(status, output) = run_stepmap(learn);
  ASSERT_EQ(status, 0) << output;
  std::ifstream clocks_file(rec / "truth" / "clocks.json");
  const auto clocks = nlohmann::json::parse(clocks_file);
  char offset[32];
  std::snprintf(offset, sizeof offset, "%.6f",
                clocks["sensors"]["head_camera"]["sensor_to_mocap_offset_s"].get<double>());
  std::tie(status, output) = run_stepmap("map camera --recording " + rec.string() + " --classes " +
                                         (dir / "classes.yaml").string() + " --time-offset " +
                                         offset + " --out " + (dir / "map").string());
  if (status != 0 && output.find("mesa-vulkan-drivers") != std::string::npos &&
      !std::getenv("STEPMAP_REQUIRE_VULKAN")) {
    GTEST_SKIP() << "SKIPPED (no Vulkan device): " << output;
  }
  ASSERT_EQ(status, 0) << output;
  std::ifstream objects_file(rec / "truth" / "objects.json");
  const auto objects = nlohmann::json::parse(objects_file);
  const nlohmann::json* patch = nullptr;
  for (const auto& o : objects) {
    if (o["name"] == "crossing_patch") patch = &o;
  }
  ASSERT_NE(patch, nullptr);
  // Its pose at the recording's first and last frames (linear between keyframes).
  const auto at = [&](double t) {
    const auto& path = (*patch)["path"];
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      const double t0 = path[k][0].get<double>(), t1 = path[k + 1][0].get<double>();
      if (t <= t1) {
        const double w = (t - t0) / (t1 - t0);
        return Eigen::Vector2d(
            (1 - w) * path[k][1].get<double>() + w * path[k + 1][1].get<double>(),
            (1 - w) * path[k][2].get<double>() + w * path[k + 1][2].get<double>());
      }
    }
    return Eigen::Vector2d(path.back()[1].get<double>(), path.back()[2].get<double>());
  };
  // Over the cells the last frame saw (the simulator's seen mask), the map shows the patch where
  // it is at that frame and nowhere else: cells it covered earlier, now seen again, are free.
  // Cells within 2 cm of the patch's outline are left out (its motion over the frame).
  const GridSpec grid = *grid_from_extent(-2, -2, 4, 4, 0.01);
  const auto seen_last =
      test::read_grid_png(rec / "truth" / "head_camera" / "seen_000059.png", grid);
  const auto obstacles = test::read_grid_png(dir / "map" / "obstacles.png", grid);
  ASSERT_FALSE(seen_last.empty() || obstacles.empty());
  const double t_last = 59 / 15.0;
  const Eigen::Vector2d now = at(t_last);
  const auto& path = (*patch)["path"];
  double yaw = 0;  // degrees along the path, linear like the position
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const double t0 = path[k][0].get<double>(), t1 = path[k + 1][0].get<double>();
    if (t_last <= t1) {
      const double w = (t_last - t0) / (t1 - t0);
      yaw = (1 - w) * path[k][3].get<double>() + w * path[k + 1][3].get<double>();
      break;
    }
  }
  const double c = std::cos(yaw), sn = std::sin(yaw);
  // Where the patch slides over another (coplanar) patch the renderer's depth test flickers
  // between the two: those cells, and 2 cm around them, are left out.
  const auto under_other_patch = [&](double x, double y) {
    for (const auto& o : objects) {
      if (!o["planar"].get<bool>() || o["name"] == "crossing_patch") continue;
      const double a = o["orientation"].get<double>();
      const double dx = x - o["x"].get<double>(), dy = y - o["y"].get<double>();
      const double ou = std::abs(std::cos(a) * dx + std::sin(a) * dy);
      const double ov = std::abs(-std::sin(a) * dx + std::cos(a) * dy);
      if (ou < o["major_axis"].get<double>() / 2 + 0.02 &&
          ov < o["minor_axis"].get<double>() / 2 + 0.02) {
        return true;
      }
    }
    return false;
  };
  std::size_t under = 0, under_mapped = 0, stale = 0, seen_free = 0;
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const std::size_t cell = grid.index(i, j);
      if (!seen_last[cell]) continue;
      const Eigen::Vector2d d = Eigen::Vector2d(grid.cell_centre_x(i), grid.cell_centre_y(j)) - now;
      const double u = std::abs(c * d.x() + sn * d.y()), v = std::abs(-sn * d.x() + c * d.y());
      const double outside = std::max(u, v) - 0.25;  // a 0.5 m square
      if (std::abs(outside) < 0.02) continue;
      if (under_other_patch(grid.cell_centre_x(i), grid.cell_centre_y(j))) continue;
      if (outside < 0) {
        ++under;
        under_mapped += obstacles[cell];
      } else {
        ++seen_free;
        stale += obstacles[cell];
      }
    }
  }
  std::printf("last frame: %zu cells under the patch, %zu mapped; %zu other cells, %zu obstacle\n",
              under, under_mapped, seen_free, stale);
  ASSERT_GT(under, 500u) << "the patch must be in the last frame's view";
  EXPECT_GE(under_mapped, under * 95 / 100);
  // Elsewhere only the scene's other patches (red, blue) may be obstacles, not the orange trail.
  std::size_t trail = 0;
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const std::size_t cell = grid.index(i, j);
      if (!seen_last[cell] || !obstacles[cell]) continue;
      const Eigen::Vector2d p(grid.cell_centre_x(i), grid.cell_centre_y(j));
      if (under_other_patch(p.x(), p.y())) continue;
      // The patch swept the segment from (0, -1.6) toward `now`, 0.5 m wide.
      if (std::abs(p.x()) < 0.3 && p.y() < now.y() - 0.27) ++trail;
    }
  }
  std::printf("orange trail behind the patch in view: %zu cells\n", trail);
  EXPECT_LE(trail, 5u);  // a boundary cell or two
  if (!HasFailure()) fs::remove_all(dir);
}

// Over 10 s of `lab` the step and the boxes come into view. Warped as if they were floor, they
// disagree between frames at every offset and pulled the automatic estimate 8.6 ms off. With the
// depth path's height map of the same walk (not the truth), the estimate leaves them out and
// comes within one mocap frame of the simulator's offset.
TEST(MapCamera, ClockOffsetWithBoxesInViewLeavesOutWhatTheHeightMapRaises) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_clock_offset_heights";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path rec = dir / "rec";
  auto [status, output] =
      run_stepmap("sim --scene lab --frames 150 --seed 1 --out " + rec.string());
  ASSERT_EQ(status, 0) << output;
  std::ifstream clocks_file(rec / "truth" / "clocks.json");
  const auto clocks = nlohmann::json::parse(clocks_file);
  const double truth = clocks["sensors"]["head_camera"]["sensor_to_mocap_offset_s"].get<double>();
  char depth_offset[32];
  std::snprintf(depth_offset, sizeof depth_offset, "%.6f",
                clocks["sensors"]["depth"]["sensor_to_mocap_offset_s"].get<double>());
  std::tie(status, output) =
      run_stepmap("map depth --recording " + rec.string() + " --sensor depth --offset " +
                  depth_offset + " --grid=-2,-2,4,4,0.01 --out " + (dir / "depth").string());
  if (status != 0 && output.find("mesa-vulkan-drivers") != std::string::npos &&
      !std::getenv("STEPMAP_REQUIRE_VULKAN")) {
    GTEST_SKIP() << "SKIPPED (no Vulkan device): " << output;
  }
  ASSERT_EQ(status, 0) << output;
  {
    std::ofstream classes(dir / "classes.yaml");
    classes << "classes:\n  - {name: red, y: [60, 110], u: [90, 140], v: [190, 255]}\n";
  }
  std::tie(status, output) = run_stepmap(
      "map camera --recording " + rec.string() + " --classes " + (dir / "classes.yaml").string() +
      " --time-offset auto --height " + (dir / "depth" / "height.yaml").string() +
      " --grid=-2,-2,4,4,0.01 --out " + (dir / "map").string());
  ASSERT_EQ(status, 0) << output;
  std::printf("%s", output.c_str());
  EXPECT_NE(output.find("height-map cells above 2 cm left out"), std::string::npos) << output;
  std::ifstream estimate_file(dir / "map" / "clock_offset.json");
  const auto estimate = nlohmann::json::parse(estimate_file);
  const double estimated = estimate["sensor_to_mocap_offset_s"].get<double>();
  std::printf("clock offset with the height map: %.2f ms, truth %.2f ms\n", 1e3 * estimated,
              1e3 * truth);
  EXPECT_LT(std::abs(estimated - truth), 1.0 / 240);
  // A height map that cannot be read stops before any work.
  std::tie(status, output) =
      run_stepmap("map camera --recording " + rec.string() + " --classes " +
                  (dir / "classes.yaml").string() + " --time-offset auto --height " +
                  (dir / "none.yaml").string() + " --out " + (dir / "map2").string());
  EXPECT_EQ(status, 2);
  EXPECT_NE(output.find("--height"), std::string::npos) << output;
  if (!HasFailure()) fs::remove_all(dir);
}

// Paper 000 refined the camera's mounting on its marker body with a marker-equipped obstacle
// whose position the mocap gave. `lab-calibration` has one: the orange mat (0.5 x 0.5 m, 3 mm
// thick) on the mocap body `obstacle`, slid about 0.6 to 2 m in front of the walking robot. The
// recording's T_body_sensor is the simulator's; the test moves it by 11 mm and 0.8 degrees, and
// `calibrate mounting` must bring it back within 2 mm and 0.2 degrees of the simulator's. Seeds 2
// and 3 are the two on which the lab-dynamic crossing patch, seen at one range, left 3.04 and
// 2.15 mm (docs/localization.md).
TEST(MapCamera, MountingRefinedFromATrackedObstacle) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_mounting";
  for (const unsigned seed : {2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    fs::remove_all(dir);
    fs::create_directories(dir / "samples");
    const fs::path rec = dir / "rec";
    auto [status, output] = run_stepmap("sim --scene lab-calibration --frames 120 --seed " +
                                        std::to_string(seed) + " --out " + rec.string());
    ASSERT_EQ(status, 0) << output;
    std::vector<std::string> samples;
    write_samples(rec, dir / "samples", samples, "lab-calibration");
    std::string learn = "segment learn --margin 8 --out " + (dir / "classes.yaml").string();
    for (const auto& s : samples) learn += " --sample " + s;
    std::tie(status, output) = run_stepmap(learn);
    ASSERT_EQ(status, 0) << output;
    ASSERT_NE(output.find("calibration_mat"), std::string::npos) << output;

    auto bodies = read_bodies((rec / "bodies.yaml").string());
    ASSERT_TRUE(bodies.ok()) << bodies.message();
    const auto head = std::find_if(bodies->begin(), bodies->end(),
                                   [](const MocapBody& b) { return b.name == "head_camera_body"; });
    ASSERT_NE(head, bodies->end());
    ASSERT_TRUE(head->T_body_sensor.has_value());
    const Pose truth = *head->T_body_sensor;
    head->T_body_sensor =
        truth *
        make_pose(Eigen::Vector3d(0.008, -0.005, 0.006),
                  Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * std::numbers::pi / 180,
                                                       Eigen::Vector3d(1, 2, -1).normalized())));
    ASSERT_TRUE(write_bodies((rec / "bodies.yaml").string(), *bodies).ok());

    std::ifstream clocks_file(rec / "truth" / "clocks.json");
    const auto clocks = nlohmann::json::parse(clocks_file);
    char offset[32];
    std::snprintf(offset, sizeof offset, "%.6f",
                  clocks["sensors"]["head_camera"]["sensor_to_mocap_offset_s"].get<double>());
    const std::string base = "calibrate mounting --recording " + rec.string() + " --classes " +
                             (dir / "classes.yaml").string() + " --offset " + offset + " --out " +
                             (dir / "refined.yaml").string();
    std::tie(status, output) = run_stepmap(
        base + " --obstacle obstacle --size 0.5,0.5 --height 0.003 --class calibration_mat");
    ASSERT_EQ(status, 0) << output;
    std::printf("seed %u: %s", seed, output.c_str());
    auto refined = read_bodies((dir / "refined.yaml").string());
    ASSERT_TRUE(refined.ok()) << refined.message();
    const auto fitted = std::find_if(refined->begin(), refined->end(), [](const MocapBody& b) {
      return b.name == "head_camera_body";
    });
    ASSERT_NE(fitted, refined->end());
    const Pose error = truth.inverse() * *fitted->T_body_sensor;
    const double moved_mm = 1e3 * error.translation().norm();
    const double turned_deg = Eigen::AngleAxisd(error.linear()).angle() * 180 / std::numbers::pi;
    std::printf("seed %u: refined mounting %.2f mm and %.3f deg from the simulator's\n", seed,
                moved_mm, turned_deg);
    EXPECT_LT(moved_mm, 2.0);
    EXPECT_LT(turned_deg, 0.2);
  }

  if (!HasFailure()) fs::remove_all(dir);
}

// `calibrate mounting` checks its arguments before reading a frame: a body the recording lacks, a
// class the file lacks, a size that is not L,W and a classes file that is not there each stop it
// with the name of what was wrong, and write nothing. (A short test of its own, so that the
// sanitizer pass, which leaves out the long refinement above, runs these checks too.)
TEST(MapCamera, MountingRefusesBadArguments) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_mounting_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path rec = dir / "rec";
  auto [status, output] =
      run_stepmap("sim --scene lab-calibration --frames 4 --seed 1 --out " + rec.string());
  ASSERT_EQ(status, 0) << output;
  {
    std::ofstream classes(dir / "classes.yaml");
    classes << "classes:\n  - {name: calibration_mat, y: [60, 200], u: [40, 120], v: [150, 255]}\n";
  }
  const fs::path refined = dir / "refined.yaml";
  const std::string base =
      "calibrate mounting --recording " + rec.string() + " --offset 0 --out " + refined.string();
  const std::string classes = " --classes " + (dir / "classes.yaml").string();
  std::tie(status, output) =
      run_stepmap(base + classes + " --obstacle nobody --size 0.5,0.5 --class calibration_mat");
  EXPECT_EQ(status, 2);
  EXPECT_NE(output.find("no body 'nobody'"), std::string::npos) << output;
  std::tie(status, output) =
      run_stepmap(base + classes + " --obstacle obstacle --size 0.5,0.5 --class mauve");
  EXPECT_EQ(status, 2);
  EXPECT_NE(output.find("no class 'mauve'"), std::string::npos) << output;
  for (const char* size : {"0.5", "0.5,-1", "a,b", "0.5x0.5"}) {
    std::tie(status, output) = run_stepmap(base + classes + " --obstacle obstacle --size " + size +
                                           " --class calibration_mat");
    EXPECT_EQ(status, 2) << size;
    EXPECT_NE(output.find("LENGTH,WIDTH"), std::string::npos) << size << ": " << output;
  }
  std::tie(status, output) =
      run_stepmap(base + " --classes " + (dir / "none.yaml").string() +
                  " --obstacle obstacle --size 0.5,0.5 --class calibration_mat");
  EXPECT_EQ(status, 2);
  EXPECT_NE(output.find("none.yaml"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(refined));
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace stepmap
