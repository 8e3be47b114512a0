// `stepmap plan` end to end: a map written to disk, the plan file the command writes read back and
// checked against that map (every sole centre on a free cell, feet alternating, the last two
// steps on the goal stance, the way round the wall), the picture, the heuristic flags, and the
// clear errors it must give for bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli.h"
#include "planner_maps.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/occupancy_grid.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;
using test::run_stepmap;

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("stepmap-cli-plan-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

// 2.4 m x 1.6 m at 2 cm, a wall from the bottom edge up to 0.8 m between start and goal.
OccupancyGrid walled_room() {
  OccupancyGrid occ = test::free_room(2.4, 1.6, 0.02);
  test::mark(occ, 1.16, 0.0, 1.24, 0.8, kOccOccupied);
  return occ;
}

bool free_at(const OccupancyGrid& m, double x, double y) {
  const double fi = std::floor((x - m.grid.x0) / m.grid.resolution);
  const double fj = std::floor((y - m.grid.y0) / m.grid.resolution);
  if (fi < 0 || fj < 0 || fi >= m.grid.width || fj >= m.grid.height) return false;
  const std::int8_t v = m.at(std::uint32_t(fi), std::uint32_t(fj));
  return v >= 0 && v < 50;
}

TEST(CliPlan, PlansRoundAWallAndWritesThePlanAndThePicture) {
  const OccupancyGrid occ = walled_room();
  const fs::path map = scratch("room.yaml"), png = scratch("plan.png");
  ASSERT_TRUE(write_occupancy_map(map.string(), occ).ok());
  for (const std::string extra : {"", " --heading-heuristic", " --free-space-heuristic"}) {
    SCOPED_TRACE("flags:" + extra);
    const fs::path out = scratch("plan" + std::to_string(extra.size()) + ".json");
    const auto [code, output] =
        run_stepmap("plan --map " + map.string() +
                    " --start 0.4,0.4,0 --goal 2.0,0.4,0 --epsilon 3 --deadline-ms 30000 --out " +
                    out.string() + " --png " + png.string() + extra);
    ASSERT_EQ(code, 0) << output;
    EXPECT_NE(output.find("plan: found"), std::string::npos) << output;
    std::ifstream f(out);
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["status"], "found");
    EXPECT_EQ(j["schema"], 1);
    EXPECT_EQ(j["robot"], "hrp2");
    // The search's epsilon, or the tighter bound it proves (planner/weighted_astar.h, after ARA*).
    EXPECT_GE(j["bound"].get<double>(), 1.0);
    EXPECT_LE(j["bound"].get<double>(), 3.0);
    EXPECT_GT(j["cost"].get<double>(), 0.0);
    EXPECT_GT(j["expansions"].get<int>(), 0);
    const auto& steps = j["steps"];
    ASSERT_GE(steps.size(), 8u) << "round the wall takes more than a few steps";
    std::string last_foot = j["start"]["support"];
    double highest = 0;
    for (const auto& s : steps) {
      const double x = s["x"], y = s["y"];
      EXPECT_TRUE(free_at(occ, x, y)) << "a sole centre on the wall or off the map: " << s;
      EXPECT_NE(s["foot"], last_foot) << "the feet alternate";
      EXPECT_EQ(s["z"].get<double>(), 0.0);
      last_foot = s["foot"];
      highest = std::max(highest, y);
    }
    EXPECT_GT(highest, 0.8) << "the plan goes round the wall's top";
    // The goal stance: soles 0.19 m apart about (2.0, 0.4), heading 0; the plan ends on it.
    for (std::size_t k = steps.size() - 2; k < steps.size(); ++k) {
      const auto& s = steps[k];
      const double gy = s["foot"] == "left" ? 0.495 : 0.305;
      EXPECT_LT(std::hypot(s["x"].get<double>() - 2.0, s["y"].get<double>() - gy), 0.06) << s;
      EXPECT_LT(std::abs(s["theta"].get<double>()), 0.18) << s;
    }
  }
  // The map picture (core/map_picture.h), at least 600 px, with the start, the footsteps of both
  // feet and the goal outlined in their legend's colours.
  const auto picture = read_image_rgb8(png.string());
  ASSERT_TRUE(picture.ok()) << picture.message();
  EXPECT_GE(std::max(picture->width, picture->height), 600u);
  using Rgb = std::array<std::uint8_t, 3>;
  for (const Rgb& rgb : {Rgb{30, 170, 60}, Rgb{40, 90, 230}, Rgb{220, 40, 40}, Rgb{220, 40, 220}}) {
    std::size_t pixels = 0;
    for (std::size_t i = 0; i + 2 < picture->pixels.size(); i += 3)
      pixels += std::equal(rgb.begin(), rgb.end(), picture->pixels.begin() + i);
    EXPECT_GT(pixels, 100u) << "no outline or legend in RGB " << int(rgb[0]) << "," << int(rgb[1])
                            << "," << int(rgb[2]);
  }
}

TEST(CliPlan, BadInputIsAClearError) {
  const OccupancyGrid occ = walled_room();
  const fs::path map = scratch("errors.yaml"), out = scratch("errors.json");
  ASSERT_TRUE(write_occupancy_map(map.string(), occ).ok());
  const std::string m = " --map " + map.string() + " --out " + out.string();
  struct Case {
    std::string args;
    int code;
    std::string says;
  };
  const fs::path corrupt = scratch("corrupt.yaml");
  std::ofstream(corrupt) << "image: nowhere.pgm\nresolution: [oops\n";
  for (const Case& c : {
           Case{"plan --start 0.4,0.4,0 --goal 2,0.4,0", 2, "give --map"},
           Case{"plan --map " + scratch("missing.yaml").string() +
                    " --start 0.4,0.4,0 --goal 2,0.4,0",
                2, "missing.yaml"},
           Case{"plan --map " + corrupt.string() + " --start 0.4,0.4,0 --goal 2,0.4,0", 2,
                "corrupt.yaml"},
           // On the wall: the search finds no plan (1, ran but not met), plan.json says why.
           Case{"plan" + m + " --start 1.2,0.4,0 --goal 2,0.4,0", 1, "start"},
           Case{"plan" + m + " --start 0.4,0.4,0 --goal 9,0.4,0", 2, "goal"},  // off the map
           Case{"plan" + m + " --start 0.4,0.4 --goal 2,0.4,0", 2, "start"},   // no heading
           Case{"plan" + m + " --start 0.4,0.4,0 --goal 2,0.4,0 --robot nobody", 2, "nobody"},
           Case{"plan" + m + " --start 0.4,0.4,0 --goal 2,0.4,0 --deadline-ms -5", 2,
                "--deadline-ms"},
           Case{"plan" + m + " --start 0.4,0.4,0 --goal 2,0.4,0 --epsilon 0.5", 2, "--epsilon"},
       }) {
    SCOPED_TRACE(c.args);
    // The message on standard error (a plan that is not found still reports on standard output).
    const test::CliRun run = test::run_stepmap_split(c.args);
    EXPECT_EQ(run.code, c.code) << run.err;
    EXPECT_NE(run.err.find(c.says), std::string::npos) << run.err;
    if (c.code == 2) {
      EXPECT_EQ(run.out, "") << "bad input prints no result";
    }
  }
}

}  // namespace
}  // namespace stepmap
