#include "stepmap/planner/plan_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/map_picture.h"
#include "stepmap/planner/geometry.h"

namespace stepmap::planner {

std::string plan_to_json(const PlanResult& plan, const RobotModel& robot) {
  nlohmann::json j;
  j["schema"] = kPlanJsonSchema;
  j["robot"] = robot.name;
  j["status"] = to_string(plan.status);
  if (!plan.reason.empty()) j["reason"] = plan.reason;
  auto foot = [](Foot f, const FootPose& p, double z) {
    return nlohmann::json{
        {"foot", to_string(f)}, {"x", p.x}, {"y", p.y}, {"theta", p.theta}, {"z", z}};
  };
  j["start"] = {{"support", to_string(plan.start.support)},
                {"left", foot(Foot::Left, plan.start.left, plan.start.left_z)},
                {"right", foot(Foot::Right, plan.start.right, plan.start.right_z)}};
  j["steps"] = nlohmann::json::array();
  for (const Footstep& s : plan.steps) j["steps"].push_back(foot(s.foot, s.pose, s.z));
  j["cost"] = plan.cost;
  j["expansions"] = plan.expansions;
  j["states"] = plan.states;
  j["time_s"] = plan.time_s;
  j["bound"] = std::isfinite(plan.bound) ? nlohmann::json(plan.bound) : nlohmann::json(nullptr);
  j["deadline_hit"] = plan.deadline_hit;
  j["reused"] = plan.reused;
  return j.dump(2);
}

static Status write_plan_json_direct(const std::string& path, const PlanResult& plan,
                                     const RobotModel& robot) {
  std::ofstream out(path);
  out << plan_to_json(plan, robot) << "\n";
  if (!out) return make_error(path + ": cannot write plan JSON");
  return ok_status();
}

Status write_plan_json(const std::string& path, const PlanResult& plan, const RobotModel& robot) {
  return write_atomically(path, [&](const std::string& temporary) {
    return write_plan_json_direct(temporary, plan, robot);
  });
}

namespace {

// The soles of a stance, or of one footstep, as outlines in `rgb` with their legend entry.
void add_sole(std::vector<MapOutline>& outlines, const RobotModel& robot, const FootPose& f,
              std::array<std::uint8_t, 3> rgb, const std::string& legend) {
  MapOutline o;
  for (const Vec2& v : foot_corners(f, robot.foot_length, robot.foot_width))
    o.corners.emplace_back(v.x, v.y);
  o.rgb = rgb;
  o.legend = legend;
  outlines.push_back(std::move(o));
}

}  // namespace

ImageRGB8 draw_plan(const Terrain& terrain, const RobotModel& robot, const PlanResult& plan,
                    const Stance& goal) {
  // Drawn and listed in this order: the start, the steps, and the goal over the last steps.
  std::vector<MapOutline> outlines;
  for (Foot f : {Foot::Left, Foot::Right})
    add_sole(outlines, robot, plan.start.foot(f), {30, 170, 60}, "start");
  for (const Footstep& s : plan.steps) {
    const bool left = s.foot == Foot::Left;
    add_sole(
        outlines, robot, s.pose,
        left ? std::array<std::uint8_t, 3>{40, 90, 230} : std::array<std::uint8_t, 3>{220, 40, 40},
        left ? "left footstep" : "right footstep");
  }
  for (Foot f : {Foot::Left, Foot::Right})
    add_sole(outlines, robot, goal.foot(f), {220, 40, 220}, "goal");
  if (terrain.occupancy()) return occupancy_picture(*terrain.occupancy(), outlines);
  // A height map alone: its own range of heights on the colour bar.
  const HeightMap& heights = *terrain.heights();
  float low = 0, high = 0;
  bool any = false;
  for (float v : heights.height) {
    if (!std::isfinite(v)) continue;
    low = any ? std::min(low, v) : v;
    high = any ? std::max(high, v) : v;
    any = true;
  }
  return height_picture(heights, low, high > low ? high : low + 0.1f, outlines);
}

}  // namespace stepmap::planner
