// `stepmap map depth` end to end on a simulated `lab` walk: the Vulkan depth path (points,
// scatter-max, merge, median) localized by the simulated mocap, scored against the simulator's
// truth height map over the cells the map observed. The bounds are what this first version must
// hold, not the final 1 cm: the ToF's offset pattern, its flying pixels and the robot's
// own feet are not filtered yet (docs/ARCHITECTURE.md, the depth path).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/height_map.h"

#include "tests/cli.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

using test::run_stepmap;

struct Score {
  double rmse = 0, coverage = 0;
  double inlier_rmse = 0;  // over cells within 5 cm of the truth
  double outliers = 0;     // fraction of observed cells off by more than 5 cm
  std::size_t observed = 0;
};

// RMSE over observed cells; coverage = observed / truth cells inside the observed bounding box
// (a filter cannot buy accuracy by dropping cells without losing coverage).
Score score(const HeightMap& map, const HeightMap& truth) {
  Score s;
  double sum2 = 0;
  std::uint32_t i0 = map.grid.width, i1 = 0, j0 = map.grid.height, j1 = 0;
  for (std::uint32_t j = 0; j < map.grid.height; ++j) {
    for (std::uint32_t i = 0; i < map.grid.width; ++i) {
      const float h = map.at(i, j);
      if (!std::isfinite(h)) continue;
      ++s.observed;
      const double e = h - truth.at(i, j);
      sum2 += e * e;
      if (std::abs(e) > 0.05) {
        s.outliers += 1;
      } else {
        s.inlier_rmse += e * e;
      }
      i0 = std::min(i0, i);
      i1 = std::max(i1, i);
      j0 = std::min(j0, j);
      j1 = std::max(j1, j);
    }
  }
  s.rmse = s.observed ? std::sqrt(sum2 / s.observed) : 1e9;
  s.inlier_rmse = s.observed ? std::sqrt(s.inlier_rmse / (s.observed - s.outliers)) : 1e9;
  s.outliers = s.observed ? s.outliers / s.observed : 1;
  s.coverage =
      s.observed ? static_cast<double>(s.observed) / ((i1 - i0 + 1.0) * (j1 - j0 + 1.0)) : 0;
  return s;
}

TEST(MapDepth, SimulatedLabAgainstTruth) {
  const fs::path dir = fs::temp_directory_path() / "stepmap_map_depth_lab";
  fs::remove_all(dir);
  auto [status, output] = run_stepmap("sim --scene lab --frames 20 --seed 8 --out " + dir.string());
  ASSERT_EQ(status, 0) << output;
  std::ifstream clocks_file(dir / "truth" / "clocks.json");
  const auto clocks = nlohmann::json::parse(clocks_file);
  auto truth = read_height_map((dir / "truth" / "height.yaml").string());
  ASSERT_TRUE(truth.ok()) << truth.message();
  for (const std::string sensor : {"tof", "depth"}) {
    const double offset = clocks["sensors"][sensor]["sensor_to_mocap_offset_s"].get<double>();
    char offset_text[32];
    std::snprintf(offset_text, sizeof offset_text, "%.6f", offset);
    std::tie(status, output) = run_stepmap(
        "map depth --recording " + dir.string() + " --sensor " + sensor + " --offset " +
        offset_text + " --grid=-2,-2,4,4,0.01 --out " + (dir / ("map_" + sensor)).string());
    if (status != 0 && output.find("mesa-vulkan-drivers") != std::string::npos &&
        !std::getenv("STEPMAP_REQUIRE_VULKAN")) {
      GTEST_SKIP() << "SKIPPED (no Vulkan device): " << output;
    }
    ASSERT_EQ(status, 0) << output;
    auto map = read_height_map((dir / ("map_" + sensor) / "height.yaml").string());
    ASSERT_TRUE(map.ok()) << map.message();
    const Score s = score(*map, *truth);
    std::printf(
        "%s: %zu cells observed, RMSE %.4f m against truth (%.4f m within 5 cm, %.2f %% beyond), "
        "coverage %.3f\n%s",
        sensor.c_str(), s.observed, s.rmse, s.inlier_rmse, 100 * s.outliers, s.coverage,
        output.c_str());
    EXPECT_GT(s.observed, 20000u);
    EXPECT_GT(s.coverage, 0.5);
    // Z-depth: 1 mm quantization and edge holes; ToF: the +-2 cm offset pattern unfiltered. The
    // cells beyond 5 cm are box rims seen only from the side (their top never in view: the
    // maximum seen is below the truth), under 1 % of the cells.
    EXPECT_LT(s.rmse, 0.03);
    EXPECT_LT(s.inlier_rmse, sensor == "depth" ? 0.005 : 0.012);
    EXPECT_LT(s.outliers, 0.01);
  }
  // The same depth frames as a TUM RGB-D dataset: depth.txt, the PNGs (at this recording's 1000
  // counts per metre), and the sensor's trajectory (the truth's, at the frames' stamps).
  {
    std::ofstream list(dir / "depth" / "depth.txt");
    list << "# timestamp filename\n";
    std::ifstream frames(dir / "depth" / "frames.csv");
    std::string line;
    std::getline(frames, line);  // header
    while (std::getline(frames, line)) {
      const auto a = line.find(','), b = line.find(',', a + 1);
      list << line.substr(a + 1, b - a - 1) << " " << line.substr(b + 1) << "\n";
    }
  }
  std::tie(status, output) = run_stepmap(
      "map depth --tum " + (dir / "depth").string() + " --poses " +
      (dir / "truth" / "depth.txt").string() + " --calib " + (dir / "depth.yaml").string() +
      " --depth-scale 1000 --grid=-2,-2,4,4,0.01 --out " + (dir / "map_tum").string());
  ASSERT_EQ(status, 0) << output;
  auto tum_map = read_height_map((dir / "map_tum" / "height.yaml").string());
  ASSERT_TRUE(tum_map.ok()) << tum_map.message();
  const Score tum = score(*tum_map, *truth);
  std::printf("TUM input: %zu cells, %.4f m within 5 cm, %.2f %% beyond\n%s", tum.observed,
              tum.inlier_rmse, 100 * tum.outliers, output.c_str());
  EXPECT_GT(tum.observed, 20000u);
  EXPECT_LT(tum.inlier_rmse, 0.005);
  EXPECT_LT(tum.outliers, 0.01);
  // A recording whose poses are missing for every frame (no mocap body fits) merges nothing.
  std::tie(status, output) =
      run_stepmap("map depth --recording " + dir.string() + " --sensor tof --offset 100 --out " +
                  (dir / "nothing").string());
  EXPECT_NE(status, 0);
  EXPECT_NE(output.find("skipped"), std::string::npos) << output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stepmap

#include "reference/depth_points.h"
#include "sim/scene.h"
#include "sim/sensors.h"

namespace stepmap {
namespace {

// The flying-pixel rule against the simulator's mixed-pixel mask: posts in front of a wall (and
// the floor), seen by the SR-2 model with its noise and offset pattern, uncorrected.
TEST(MapDepth, FlyingPixelFilterAgainstTheMixedPixelTruth) {
  auto scene = sim::parse_scene(
      "floor: {tile: 0}\nobjects:\n"
      "  - {name: post_a, type: box, size: [0.1, 0.25, 3], pose: [1.6, 0.313, 0]}\n"
      "  - {name: post_b, type: cylinder, radius: 0.08, height: 3, pose: [2.2, -0.41, 0]}\n"
      "  - {name: box, type: box, size: [0.4, 0.4, 0.5], pose: [1.2, -0.05, 20]}\n"
      "  - {name: wall, type: box, size: [0.2, 12, 4], pose: [4.1, 0, 0]}\n",
      "posts");
  ASSERT_TRUE(scene.ok()) << scene.message();
  auto traced = sim::TracedScene::build(*scene, 0);
  ASSERT_TRUE(traced.ok());
  const CameraModel tof = sim::swissranger_sr2();
  const sim::CameraRays rays = sim::make_camera_rays(tof, 2);
  std::size_t mixed = 0, mixed_removed = 0, good = 0, good_removed = 0;
  for (int view = 0; view < 4; ++view) {
    // Looking along +x from 1.2 m, panned and pitched a little per view.
    const double pan = 0.12 * (view - 1.5), pitch = 0.15 + 0.05 * view;
    Pose T = Pose::Identity();
    Eigen::Matrix3d look;
    look << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    T.linear() = Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() * look;
    T.translation() = Eigen::Vector3d(0, 0, 1.2);
    sim::TofOptions options;
    options.frame = static_cast<std::uint64_t>(view);
    const sim::TofFrame f = sim::render_tof(*traced, rays, T, options);
    const auto flying = reference::flying_pixels(f.range.metres, {}, tof.width, 0.03f);
    for (std::size_t i = 0; i < f.mixed.size(); ++i) {
      if (!std::isfinite(f.range.metres[i])) continue;
      if (f.mixed[i]) {
        ++mixed;
        mixed_removed += flying[i];
      } else {
        ++good;
        good_removed += flying[i];
      }
    }
  }
  const double removed = static_cast<double>(mixed_removed) / mixed;
  const double kept = 1.0 - static_cast<double>(good_removed) / good;
  std::printf(
      "flying-pixel filter: %zu mixed pixels, %.1f %% removed; %zu good pixels, %.2f %% kept\n",
      mixed, 100 * removed, good, 100 * kept);
  ASSERT_GT(mixed, 200u);
  EXPECT_GE(removed, 0.90);  // the bounds
  EXPECT_GE(kept, 0.99);
}

}  // namespace
}  // namespace stepmap
