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

#include "core/calibration_file.h"
#include "core/occupancy_grid.h"
#include "core/recording.h"
#include "sim/scene.h"
#include "sim/sensors.h"
#include "sim/tracer.h"
#include "tests/cli.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;
using test::run_stepmap;

// A grid-aligned mask PNG (row 0 = the highest y) as row-major cells, row 0 = the lowest y.
std::vector<std::uint8_t> read_grid_png(const fs::path& file, const GridSpec& grid) {
  const cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  std::vector<std::uint8_t> mask;
  if (image.empty() || static_cast<std::uint32_t>(image.cols) != grid.width ||
      static_cast<std::uint32_t>(image.rows) != grid.height) {
    return mask;
  }
  mask.resize(grid.cell_count());
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      mask[grid.index(i, j)] =
          image.at<std::uint8_t>(static_cast<int>(grid.height - 1 - j), static_cast<int>(i)) != 0;
    }
  }
  return mask;
}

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
    const auto m = read_grid_png(entry.path(), grid);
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
  const auto obstacles = read_grid_png(map / "obstacles.png", grid);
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
void write_samples(const fs::path& rec, const fs::path& dir, std::vector<std::string>& args) {
  auto scene = sim::load_scene("lab");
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
  // The occupancy grid came with it, in map_server form.
  auto occupancy = read_occupancy_map((map / "occupancy.yaml").string());
  ASSERT_TRUE(occupancy.ok()) << occupancy.message();
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace stepmap
