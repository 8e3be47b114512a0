#include "stepmap/sim/scene.h"

#include <Eigen/Geometry>

#include <limits>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

namespace stepmap::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A parse error carrying the line of the offending node.
struct SceneError : std::runtime_error {
  SceneError(const YAML::Node& node, const std::string& what)
      : std::runtime_error("line " + std::to_string(node.Mark().line + 1) + ": " + what) {}
};

void allow_only(const YAML::Node& map, const std::set<std::string>& allowed,
                const std::string& what) {
  if (!map.IsMap()) throw SceneError(map, what + " must be a mapping");
  for (const auto& item : map) {
    const auto key = item.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw SceneError(item.first,
                       "unknown field '" + key + "' in " + what + " (fields: " + list + ")");
    }
  }
}

double number(const YAML::Node& node, const std::string& field) {
  try {
    const double v = node.as<double>();
    if (!std::isfinite(v)) throw SceneError(node, "field '" + field + "' is not finite");
    return v;
  } catch (const YAML::Exception&) {
    throw SceneError(node, "field '" + field + "' must be a number");
  }
}

double positive(const YAML::Node& node, const std::string& field) {
  const double v = number(node, field);
  if (!(v > 0))
    throw SceneError(node,
                     "field '" + field + "' must be positive (got " + std::to_string(v) + ")");
  return v;
}

std::vector<double> numbers(const YAML::Node& node, const std::string& field, std::size_t count) {
  if (!node.IsSequence() || node.size() != count) {
    throw SceneError(
        node, "field '" + field + "' must be a list of " + std::to_string(count) + " numbers");
  }
  std::vector<double> v;
  for (const auto& n : node) v.push_back(number(n, field));
  return v;
}

Colour colour(const YAML::Node& node) {
  const auto v = numbers(node, "colour", 3);
  Colour c{};
  for (int i = 0; i < 3; ++i) {
    if (v[static_cast<std::size_t>(i)] < 0 || v[static_cast<std::size_t>(i)] > 255) {
      throw SceneError(node, "field 'colour' entries must be 0..255");
    }
    c[static_cast<std::size_t>(i)] =
        static_cast<std::uint8_t>(std::lround(v[static_cast<std::size_t>(i)]));
  }
  return c;
}

const YAML::Node required(const YAML::Node& map, const char* field, const std::string& what) {
  const YAML::Node n = map[field];
  if (!n) throw SceneError(map, what + " needs field '" + field + "'");
  return n;
}

std::vector<Keyframe> keyframes(const YAML::Node& node) {
  if (!node.IsSequence() || node.size() == 0)
    throw SceneError(node, "field 'path' must be a list of [t, x, y, yaw_deg]");
  std::vector<Keyframe> path;
  for (const auto& k : node) {
    const auto v = numbers(k, "path", 4);
    if (!path.empty() && !(v[0] > path.back().t))
      throw SceneError(k, "field 'path': times must increase");
    path.push_back({v[0], v[1], v[2], v[3] * kDeg});
  }
  return path;
}

Primitive box(double cx, double cy, double z0, double lx, double ly, double lz) {
  return {PrimitiveKind::kBox, Eigen::Vector3d(cx, cy, z0), Eigen::Vector3d(lx, ly, lz)};
}

SceneObject parse_object(const YAML::Node& n) {
  if (!n.IsMap()) throw SceneError(n, "an object must be a mapping");
  SceneObject o;
  const std::string type = required(n, "type", "an object").as<std::string>();
  o.name = required(n, "name", "an object").as<std::string>();
  const std::string what = "object '" + o.name + "'";
  std::set<std::string> common{"name", "type", "pose", "colour", "reflectivity", "path", "body"};
  auto allow = [&](std::set<std::string> extra) {
    extra.insert(common.begin(), common.end());
    allow_only(n, extra, what);
  };
  if (type == "patch") {
    allow({"size", "thickness"});
    o.kind = ObjectKind::kPatch;
    const auto s = numbers(required(n, "size", what), "size", 2);
    const double t = n["thickness"] ? positive(n["thickness"], "thickness") : 0.003;
    if (!(s[0] > 0 && s[1] > 0)) throw SceneError(n["size"], "field 'size' must be positive");
    o.parts.push_back(box(0, 0, 0, s[0], s[1], t));
  } else if (type == "box") {
    allow({"size"});
    o.kind = ObjectKind::kBox;
    const auto s = numbers(required(n, "size", what), "size", 3);
    if (!(s[0] > 0 && s[1] > 0 && s[2] > 0))
      throw SceneError(n["size"], "field 'size' must be positive");
    o.parts.push_back(box(0, 0, 0, s[0], s[1], s[2]));
  } else if (type == "cylinder") {
    allow({"radius", "height"});
    o.kind = ObjectKind::kCylinder;
    const double r = positive(required(n, "radius", what), "radius");
    const double h = positive(required(n, "height", what), "height");
    o.parts.push_back(
        {PrimitiveKind::kCylinder, Eigen::Vector3d::Zero(), Eigen::Vector3d(r, r, h)});
  } else if (type == "sphere") {
    allow({"radius"});
    o.kind = ObjectKind::kSphere;
    const double r = positive(required(n, "radius", what), "radius");
    o.parts.push_back(
        {PrimitiveKind::kSphere, Eigen::Vector3d::Zero(), Eigen::Vector3d(r, r, 2 * r)});
  } else if (type == "stairs") {
    // Rising along the object's +x from its origin (the foot of the first riser, centred).
    allow({"steps", "step_height", "step_depth", "width"});
    o.kind = ObjectKind::kStairs;
    const double steps = positive(required(n, "steps", what), "steps");
    if (steps != std::floor(steps) || steps > 100)
      throw SceneError(n["steps"], "field 'steps' must be a whole number up to 100");
    const double h = positive(required(n, "step_height", what), "step_height");
    const double d = positive(required(n, "step_depth", what), "step_depth");
    const double w = positive(required(n, "width", what), "width");
    for (int i = 0; i < static_cast<int>(steps); ++i)
      o.parts.push_back(box((i + 0.5) * d, 0, 0, d, w, (i + 1) * h));
  } else if (type == "table" || type == "chair") {
    const bool chair = type == "chair";
    allow(chair ? std::set<std::string>{"size", "leg", "seat", "back"}
                : std::set<std::string>{"size", "leg", "top"});
    o.kind = chair ? ObjectKind::kChair : ObjectKind::kTable;
    const auto s = numbers(required(n, "size", what), "size", 3);  // length, width, top/seat height
    if (!(s[0] > 0 && s[1] > 0 && s[2] > 0))
      throw SceneError(n["size"], "field 'size' must be positive");
    const double leg = n["leg"] ? positive(n["leg"], "leg") : (chair ? 0.04 : 0.05);
    const double top = chair ? (n["seat"] ? positive(n["seat"], "seat") : 0.04)
                             : (n["top"] ? positive(n["top"], "top") : 0.03);
    if (2 * leg >= std::min(s[0], s[1]) || top >= s[2])
      throw SceneError(n, what + ": legs or top too big for its size");
    o.parts.push_back(box(0, 0, s[2] - top, s[0], s[1], top));
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        o.parts.push_back(
            box(sx * (s[0] - leg) / 2, sy * (s[1] - leg) / 2, 0, leg, leg, s[2] - top));
      }
    }
    if (chair) {
      const double back = n["back"] ? positive(n["back"], "back") : 0.45;
      o.parts.push_back(box(-(s[0] - leg) / 2, 0, s[2], leg, s[1], back));
    }
  } else {
    throw SceneError(n["type"], what + ": unknown type '" + type +
                                    "' (patch, box, cylinder, sphere, stairs, table, chair)");
  }
  const auto pose = numbers(required(n, "pose", what), "pose", 3);
  o.x = pose[0];
  o.y = pose[1];
  o.yaw = pose[2] * kDeg;
  if (n["colour"]) o.colour = colour(n["colour"]);
  if (n["reflectivity"]) {
    o.reflectivity = number(n["reflectivity"], "reflectivity");
    if (o.reflectivity <= 0 || o.reflectivity > 1)
      throw SceneError(n["reflectivity"], "field 'reflectivity' must be in (0, 1]");
  }
  if (n["path"]) o.path = keyframes(n["path"]);
  if (n["body"]) o.body = n["body"].as<std::string>();
  return o;
}

}  // namespace

Result<Scene> parse_scene(const std::string& text, const std::string& source) {
  Scene scene;
  try {
    const YAML::Node root = YAML::Load(text);
    allow_only(root, {"name", "area", "floor", "light", "objects", "goal", "overhead", "robot"},
               "the scene");
    scene.name = root["name"] ? root["name"].as<std::string>()
                              : std::filesystem::path(source).stem().string();
    if (root["area"]) {
      const auto a = numbers(root["area"], "area", 2);
      if (!(a[0] > 0 && a[1] > 0)) throw SceneError(root["area"], "field 'area' must be positive");
      scene.area_x = a[0];
      scene.area_y = a[1];
    }
    if (const YAML::Node f = root["floor"]) {
      allow_only(f, {"colour", "tile", "tile_colour", "reflectivity"}, "floor");
      if (f["colour"]) scene.floor.colour = colour(f["colour"]);
      if (f["tile_colour"]) scene.floor.tile_colour = colour(f["tile_colour"]);
      if (f["tile"]) {
        scene.floor.tile = number(f["tile"], "tile");
        if (scene.floor.tile < 0) throw SceneError(f["tile"], "field 'tile' must not be negative");
      }
      if (f["reflectivity"]) scene.floor.reflectivity = positive(f["reflectivity"], "reflectivity");
    }
    if (const YAML::Node l = root["light"]) {
      allow_only(l, {"direction", "ambient"}, "light");
      if (l["direction"]) {
        const auto d = numbers(l["direction"], "direction", 3);
        scene.light.direction = Eigen::Vector3d(d[0], d[1], d[2]);
        if (scene.light.direction.norm() < 1e-9)
          throw SceneError(l["direction"], "field 'direction' is zero");
      }
      if (l["ambient"]) scene.light.ambient = number(l["ambient"], "ambient");
    }
    scene.light.direction.normalize();
    std::set<std::string> names;
    if (const YAML::Node objects = root["objects"]) {
      if (!objects.IsSequence()) throw SceneError(objects, "field 'objects' must be a list");
      for (const auto& o : objects) {
        SceneObject object = parse_object(o);
        if (!names.insert(object.name).second)
          throw SceneError(o, "object name '" + object.name + "' is used twice");
        scene.objects.push_back(std::move(object));
      }
    }
    if (const YAML::Node g = root["goal"]) {
      allow_only(g, {"pose", "path"}, "goal");
      const auto p = numbers(required(g, "pose", "goal"), "pose", 3);
      scene.goal = Keyframe{0, p[0], p[1], p[2] * kDeg};
      if (g["path"]) scene.goal_path = keyframes(g["path"]);
    }
    if (const YAML::Node c = root["overhead"]) {
      allow_only(c, {"position", "height", "yaw"}, "overhead");
      OverheadCamera cam;
      if (c["position"]) {
        const auto p = numbers(c["position"], "position", 2);
        cam.x = p[0];
        cam.y = p[1];
      }
      if (c["height"]) cam.height = positive(c["height"], "height");
      if (c["yaw"]) cam.yaw = number(c["yaw"], "yaw") * kDeg;
      scene.overhead = cam;
    }
    if (const YAML::Node r = root["robot"]) {
      allow_only(r, {"start", "waypoints"}, "robot");
      if (r["start"]) {
        const auto s = numbers(r["start"], "start", 3);
        scene.robot_start_x = s[0];
        scene.robot_start_y = s[1];
        scene.robot_start_yaw = s[2] * kDeg;
      }
      if (r["waypoints"]) {
        if (!r["waypoints"].IsSequence())
          throw SceneError(r["waypoints"], "field 'waypoints' must be a list of [x, y]");
        for (const auto& w : r["waypoints"]) {
          const auto v = numbers(w, "waypoints", 2);
          scene.robot_waypoints.emplace_back(v[0], v[1]);
        }
      }
    }
  } catch (const SceneError& e) {
    return make_error(source + ": " + e.what());
  } catch (const YAML::Exception& e) {
    return make_error(source + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return scene;
}

Result<Scene> load_scene_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(path + ": scene file missing or unreadable");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), path);
}

Result<Scene> load_scene(const std::string& name_or_path) {
  if (const char* yaml = embedded_scene_yaml(name_or_path)) return parse_scene(yaml, name_or_path);
  if (std::filesystem::exists(name_or_path)) return load_scene_file(name_or_path);
  std::string names;
  for (const auto& n : embedded_scene_names()) names += (names.empty() ? "" : ", ") + n;
  return make_error("scene '" + name_or_path + "': neither an embedded scene (" + names +
                    ") nor a file");
}

Keyframe path_at(const std::vector<Keyframe>& path, double t) {
  if (t <= path.front().t) return path.front();
  if (t >= path.back().t) return path.back();
  std::size_t i = 1;
  while (path[i].t < t) ++i;
  const Keyframe& a = path[i - 1];
  const Keyframe& b = path[i];
  const double s = (t - a.t) / (b.t - a.t);
  double dyaw = std::remainder(b.yaw - a.yaw, 2 * std::numbers::pi);
  return {t, a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), a.yaw + s * dyaw};
}

namespace {

void retarget(std::vector<Keyframe>& path, const Keyframe& now, double x, double y, double yaw,
              double duration) {
  std::vector<Keyframe> kept;
  for (const Keyframe& k : path) {
    if (k.t < now.t) kept.push_back(k);
  }
  kept.push_back(now);
  kept.push_back({now.t + std::max(duration, 1e-6), x, y, yaw});
  path = std::move(kept);
}

}  // namespace

Status move_object(Scene& scene, const std::string& name, double t_now, double x, double y,
                   double yaw, double duration_s) {
  if (!std::isfinite(t_now) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw) ||
      !(duration_s >= 0)) {
    return make_error("move_object: non-finite pose, time or negative duration");
  }
  for (SceneObject& o : scene.objects) {
    if (o.name != name) continue;
    retarget(o.path, object_pose_at(o, t_now), x, y, yaw, duration_s);
    return ok_status();
  }
  return make_error("move_object: the scene has no object '" + name + "'");
}

Status move_goal(Scene& scene, double t_now, double x, double y, double yaw, double duration_s) {
  if (!scene.goal) return make_error("move_goal: the scene has no goal");
  if (!std::isfinite(t_now) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw) ||
      !(duration_s >= 0)) {
    return make_error("move_goal: non-finite pose, time or negative duration");
  }
  Keyframe now = scene.goal_path.empty() ? *scene.goal : path_at(scene.goal_path, t_now);
  now.t = t_now;
  retarget(scene.goal_path, now, x, y, yaw, duration_s);
  return ok_status();
}

Scene tof_wall_scene(double distance, double reflectivity) {
  Scene scene;
  scene.name = "tof-wall";
  scene.area_x = scene.area_y = 2 * distance + 4;
  scene.floor.tile = 0;
  SceneObject wall;
  wall.name = "wall";
  wall.kind = ObjectKind::kBox;
  wall.reflectivity = reflectivity;
  wall.x = distance + 0.1;  // its near face at `distance`
  wall.parts.push_back(
      {PrimitiveKind::kBox, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 4 * distance + 8, 6)});
  scene.objects.push_back(std::move(wall));
  return scene;
}

Keyframe object_pose_at(const SceneObject& o, double t) {
  if (o.path.empty()) return {t, o.x, o.y, o.yaw};
  return path_at(o.path, t);
}

Pose object_transform(const SceneObject& o, double t) {
  const Keyframe k = object_pose_at(o, t);
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(k.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(k.x, k.y, 0);
  return p;
}

double footprint_distance(const SceneObject& object, double t, const Eigen::Vector2d& p) {
  const Pose T = object_transform(object, t);
  const double yaw = yaw_of(T);
  double best = std::numeric_limits<double>::infinity();
  for (const Primitive& part : object.parts) {
    const Eigen::Vector2d c = (T * part.centre).head<2>();
    if (part.kind != PrimitiveKind::kBox) {
      best = std::min(best, (p - c).norm() - part.size.x());
      continue;
    }
    const Eigen::Vector2d q = Eigen::Rotation2Dd(-yaw) * (p - c);
    const Eigen::Vector2d d(std::abs(q.x()) - part.size.x() / 2,
                            std::abs(q.y()) - part.size.y() / 2);
    const double outside = Eigen::Vector2d(std::max(d.x(), 0.0), std::max(d.y(), 0.0)).norm();
    best = std::min(best, outside + std::min(std::max(d.x(), d.y()), 0.0));
  }
  return best;
}

double sole_clearance(const Scene& scene, double t, double x, double y, double yaw, double length,
                      double width) {
  const Eigen::Rotation2Dd R(yaw);
  double best = std::numeric_limits<double>::infinity();
  constexpr int kSamples = 20;
  for (const SceneObject& object : scene.objects) {
    for (int i = 0; i <= kSamples; ++i) {
      for (int j = 0; j <= kSamples; ++j) {
        const Eigen::Vector2d local((static_cast<double>(i) / kSamples - 0.5) * length,
                                    (static_cast<double>(j) / kSamples - 0.5) * width);
        best = std::min(best, footprint_distance(object, t, Eigen::Vector2d(x, y) + R * local));
      }
    }
  }
  return best;
}

}  // namespace stepmap::sim
