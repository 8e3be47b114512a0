#pragma once
// Synthetic worlds: a floor plane with objects built from primitives (boxes, cylinders, stairs,
// tables, chairs, flat coloured floor patches), each with a colour, optionally moving along a
// keyframed path, optionally carrying a mocap body. Scenes come from YAML files (schema in
// docs/SCENES.md) or from the embedded defaults (`lab`, `lab-dynamic`, `lab-calibration`, `stairs`,
// `overhead`). The scene is plain data; sim/tracer.h turns it into Embree geometry at a given time.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/pose.h"

namespace stepmap::sim {

using Colour = std::array<std::uint8_t, 3>;

// A time-parametrized planar path: (t, x, y, yaw) keyframes, linearly interpolated (yaw along
// the shorter arc), held constant before the first and after the last.
struct Keyframe {
  double t = 0, x = 0, y = 0, yaw = 0;
};

// Box: a cuboid of `size` (x, y, z) standing on z = base_z, centred at the object origin.
// Cylinder: vertical, radius size.x, height size.z. Sphere: radius size.x, resting on base_z.
enum class PrimitiveKind { kBox, kCylinder, kSphere };
struct Primitive {
  PrimitiveKind kind = PrimitiveKind::kBox;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // object frame; z is the bottom face
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

enum class ObjectKind { kPatch, kBox, kCylinder, kSphere, kStairs, kTable, kChair };

struct SceneObject {
  std::string name;
  ObjectKind kind = ObjectKind::kBox;
  Colour colour{128, 128, 128};
  double reflectivity = 0.6;  // ToF amplitude
  double x = 0, y = 0, yaw = 0;
  std::vector<Primitive> parts;  // in the object frame
  std::vector<Keyframe> path;    // empty: static
  std::string body;              // mocap body riding on the object ("" = none)
  bool planar() const { return kind == ObjectKind::kPatch; }
};

struct Light {
  Eigen::Vector3d direction{0.3, 0.2, -1.0};  // towards which light travels (normalised on load)
  double ambient = 0.35;
};

struct FloorLook {
  Colour colour{196, 196, 186};
  Colour tile_colour{176, 176, 168};
  double tile = 0.5;  // checker tile edge [m]; 0 = plain
  double reflectivity = 0.5;
};

// paper 001's ceiling camera: height above the floor, looking straight down.
struct OverheadCamera {
  double x = 0, y = 0, height = 2.74, yaw = 0;
};

struct Scene {
  std::string name;
  double area_x = 4, area_y = 4;  // the floor's extent, centred at the origin [m]
  FloorLook floor;
  Light light;
  std::vector<SceneObject> objects;
  std::optional<Keyframe> goal;  // goal pose (and its path)
  std::vector<Keyframe> goal_path;
  std::optional<OverheadCamera> overhead;
  // The robot's scripted walk: a start stance and waypoints of its midpoint.
  double robot_start_x = -1.5, robot_start_y = 0, robot_start_yaw = 0;
  std::vector<Eigen::Vector2d> robot_waypoints;
};

// Parses a scene; errors name the line and field (unknown field, wrong type, negative size).
Result<Scene> parse_scene(const std::string& yaml_text, const std::string& source_name);
Result<Scene> load_scene_file(const std::string& path);
// An embedded default scene by name, or a YAML file path.
Result<Scene> load_scene(const std::string& name_or_path);
std::vector<std::string> embedded_scene_names();
const char* embedded_scene_yaml(const std::string& name);  // nullptr if unknown

// Moving things at run time: from where it is at t_now, the object (or the goal) moves to
// (x, y, yaw) over `duration_s` and stays there; its later keyframes are dropped. This is how a
// program (the demo's experimenter) blocks the robot's current path while the simulation runs.
Status move_object(Scene& scene, const std::string& name, double t_now, double x, double y,
                   double yaw, double duration_s = 0.0);
Status move_goal(Scene& scene, double t_now, double x, double y, double yaw,
                 double duration_s = 0.0);

// A flat wall facing the origin at `distance` along +x, for the ToF offset calibration.
Scene tof_wall_scene(double distance, double reflectivity = 0.8);

// The object's (x, y, yaw) at time t (its keyframes, or its fixed pose).
Keyframe object_pose_at(const SceneObject& object, double t);
Keyframe path_at(const std::vector<Keyframe>& path, double t);
// Object frame -> world at time t.
Pose object_transform(const SceneObject& object, double t);

// Signed distance from a floor point to an object's footprint at time t (negative inside): box
// parts as their rectangles, spheres and cylinders as their discs. For scoring where feet land.
double footprint_distance(const SceneObject& object, double t, const Eigen::Vector2d& p);
// The closest a sole (length x width, centred at x, y, heading yaw) comes to any object's
// footprint, sampled over its area (<= 0: it stands on one).
double sole_clearance(const Scene& scene, double t, double x, double y, double yaw, double length,
                      double width);

}  // namespace stepmap::sim
