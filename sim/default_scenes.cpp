// The embedded default scenes, written in the scene file format so the same parser (and its
// checks) builds them, and so a user can copy one as the start of their own. The scripted walks
// stay on the flat floor and stop short of obstacles: the robot does not react to its world
// here; reacting (replanning around what moves) is the closed-loop demo's job.
#include <cstring>
#include <string>
#include <vector>

#include "stepmap/sim/scene.h"

namespace stepmap::sim {

namespace {

// Paper 000's 4 m x 4 m motion-capture area: coloured planar obstacles of several colours
// (a few mm thick), boxes and a step, the robot starting at the west edge facing east.
constexpr const char* kLab = R"(name: lab
area: [4.0, 4.0]
floor: {colour: [196, 196, 186], tile: 0.5, tile_colour: [176, 176, 168]}
light: {direction: [0.3, 0.2, -1.0], ambient: 0.35}
objects:
  - {name: red_patch, type: patch, size: [0.60, 0.40], pose: [-0.55, 0.25, 20], colour: [200, 40, 40]}
  - {name: blue_patch, type: patch, size: [0.45, 0.45], pose: [0.20, -0.45, -15], colour: [40, 60, 200]}
  - {name: green_patch, type: patch, size: [0.80, 0.30], pose: [0.75, 0.55, 60], colour: [40, 170, 60]}
  - {name: yellow_patch, type: patch, size: [0.35, 0.25], pose: [-0.10, 0.90, 0], colour: [220, 200, 40]}
  - {name: box_a, type: box, size: [0.40, 0.30, 0.25], pose: [0.30, 1.30, 10], colour: [150, 110, 70]}
  - {name: box_b, type: box, size: [0.30, 0.30, 0.50], pose: [1.20, -1.10, 35], colour: [120, 120, 140]}
  - {name: step, type: stairs, steps: 1, step_height: 0.08, step_depth: 0.60, width: 1.00, pose: [1.30, 0.0, 0], colour: [160, 150, 130]}
goal: {pose: [1.6, 0.0, 0]}
robot: {start: [-1.5, 0.0, 0], waypoints: [[1.1, 0.0]]}
)";

// The same room with obstacles that cross the robot's path and a goal marker that moves.
constexpr const char* kLabDynamic = R"(name: lab-dynamic
area: [4.0, 4.0]
floor: {colour: [196, 196, 186], tile: 0.5, tile_colour: [176, 176, 168]}
light: {direction: [0.3, 0.2, -1.0], ambient: 0.35}
objects:
  - {name: red_patch, type: patch, size: [0.60, 0.40], pose: [-0.55, 0.25, 20], colour: [200, 40, 40]}
  - {name: blue_patch, type: patch, size: [0.45, 0.45], pose: [0.20, -0.45, -15], colour: [40, 60, 200]}
  - {name: box_a, type: box, size: [0.40, 0.30, 0.25], pose: [0.30, 1.30, 10], colour: [150, 110, 70]}
  - name: crossing_patch
    type: patch
    size: [0.50, 0.50]
    pose: [0.0, -1.6, 0]
    colour: [220, 120, 30]
    path: [[0, 0.0, -1.6, 0], [8, 0.0, 0.0, 45], [16, 0.0, 1.6, 90]]
    body: obstacle
  - name: crossing_box
    type: box
    size: [0.35, 0.35, 0.30]
    pose: [0.9, 1.6, 0]
    colour: [90, 90, 160]
    path: [[0, 0.9, 1.6, 0], [10, 0.9, -0.2, 0], [20, 0.9, -1.6, 0]]
goal:
  pose: [1.6, 0.0, 0]
  path: [[0, 1.6, 0.0, 0], [12, 1.6, 0.8, 30], [24, 1.2, 1.2, 60]]
robot: {start: [-1.5, 0.0, 0], waypoints: [[0.4, 0.0]]}
)";

// The mounting calibration (paper 000, section VI; `stepmap calibrate mounting`): while the robot
// walks, a person slides the marker-equipped mat about in front of it, near and far, left and
// right, turning it. Seen at one range only, as the lab-dynamic crossing patch is, its outline
// tells a small pan or tilt of the camera poorly from a sideways or forward shift (3 mm off on
// some seeds); seen from 0.6 to 2 m ahead at several bearings, it tells them apart. The red
// patch is a second colour class beside it.
constexpr const char* kLabCalibration = R"(name: lab-calibration
area: [4.0, 4.0]
floor: {colour: [196, 196, 186], tile: 0.5, tile_colour: [176, 176, 168]}
light: {direction: [0.3, 0.2, -1.0], ambient: 0.35}
objects:
  - {name: red_patch, type: patch, size: [0.60, 0.40], pose: [-0.55, 0.85, 20], colour: [200, 40, 40]}
  - name: calibration_mat
    type: patch
    size: [0.50, 0.50]
    pose: [0.5, -0.6, 0]
    colour: [220, 120, 30]
    path: [[0, 0.5, -0.6, 0], [3, -0.1, 0.5, 40], [6, 0.6, -0.3, 80], [8, 0.9, 0.4, 120]]
    body: obstacle
goal: {pose: [1.6, 0.0, 0]}
robot: {start: [-1.5, 0.0, 0], waypoints: [[0.4, 0.0]]}
)";

// A staircase and a table in front of the robot.
constexpr const char* kStairs = R"(name: stairs
area: [4.0, 4.0]
floor: {colour: [190, 190, 190], tile: 0.5, tile_colour: [170, 170, 170]}
light: {direction: [-0.2, 0.4, -1.0], ambient: 0.35}
objects:
  - {name: staircase, type: stairs, steps: 4, step_height: 0.10, step_depth: 0.30, width: 1.00, pose: [0.40, -0.60, 0], colour: [170, 160, 140]}
  - {name: table, type: table, size: [1.20, 0.70, 0.72], pose: [-0.20, 0.90, 0], colour: [130, 90, 60]}
  - {name: chair, type: chair, size: [0.45, 0.45, 0.45], pose: [-0.20, 1.55, -90], colour: [80, 80, 80]}
goal: {pose: [1.9, -0.6, 0]}
robot: {start: [-1.5, -0.6, 0], waypoints: [[0.2, -0.6]]}
)";

// Paper 001's 2 m x 2 m area seen by a ceiling camera at 2.74 m: a red ball as the target and a
// blue box as the obstacle, both movable.
constexpr const char* kOverhead = R"(name: overhead
area: [2.0, 2.0]
floor: {colour: [150, 150, 150], tile: 0}
light: {direction: [0.0, 0.1, -1.0], ambient: 0.45}
overhead: {position: [0.0, 0.0], height: 2.74, yaw: 0}
objects:
  - {name: ball, type: sphere, radius: 0.05, pose: [0.70, 0.30, 0], colour: [210, 30, 30], body: target}
  - {name: obstacle, type: box, size: [0.20, 0.30, 0.15], pose: [0.10, -0.05, 0], colour: [30, 60, 200], body: obstacle}
goal: {pose: [0.70, 0.30, 0]}
robot: {start: [-0.70, 0.0, 0], waypoints: [[0.6, 0.3]]}
)";

struct Embedded {
  const char* name;
  const char* yaml;
};
constexpr Embedded kScenes[] = {{"lab", kLab},
                                {"lab-dynamic", kLabDynamic},
                                {"lab-calibration", kLabCalibration},
                                {"stairs", kStairs},
                                {"overhead", kOverhead}};

}  // namespace

std::vector<std::string> embedded_scene_names() {
  std::vector<std::string> names;
  for (const auto& s : kScenes) names.emplace_back(s.name);
  return names;
}

const char* embedded_scene_yaml(const std::string& name) {
  for (const auto& s : kScenes) {
    if (name == s.name) return s.yaml;
  }
  return nullptr;
}

}  // namespace stepmap::sim
