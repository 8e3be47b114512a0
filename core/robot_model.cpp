#include "stepmap/core/robot_model.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>

#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {

constexpr double kDeg = M_PI / 180.0;

RobotModel hrp2() {
  RobotModel r;
  r.name = "hrp2";
  r.foot_length = 0.24;
  r.foot_width = 0.14;
  r.stance_width = 0.19;
  r.step_over_height = 0.05;
  r.max_step_up = 0.15;
  r.max_step_down = 0.15;
  r.max_foothold_spread = 0.01;
  r.step_cycle_s = 0.8;
  r.chain = hrp2_chain();
  const double y = -r.stance_width;
  for (double dx : {-0.10, 0.0, 0.10, 0.20, 0.30}) r.steps.push_back({dx, y, 0});
  for (double dx : {0.0, 0.10, 0.20}) r.steps.push_back({dx, y - 0.05, 0});  // side steps outward
  r.steps.push_back({0.0, y + 0.03, 0});                                     // closing side step
  for (double dx : {0.0, 0.10, 0.20}) {
    r.steps.push_back({dx, y, -15 * kDeg});
    r.steps.push_back({dx, y, 15 * kDeg});
  }
  // Turns on the spot, wider than the stance: a sole turned 30 degrees reaches 12 cm to the
  // side, and at less than 19 cm it would overlap the support sole.
  r.steps.push_back({0.0, y - 0.02, -30 * kDeg});
  r.steps.push_back({0.0, y - 0.02, 30 * kDeg});
  return r;
}

RobotModel nao() {
  // Paper 001's ten element steps: forward (two lengths), backward, side step, turns on the spot
  // outward and inward, forward with a turn each way, forward with a side step, and the closing
  // step that brings the feet together at the nominal width.
  RobotModel r;
  r.name = "nao";
  r.foot_length = 0.16;
  r.foot_width = 0.088;
  r.stance_width = 0.10;
  r.step_over_height = 0.01;
  r.max_step_up = 0.015;
  r.max_step_down = 0.015;
  r.max_foothold_spread = 0.005;
  r.step_cycle_s = 0.5;
  r.chain = nao_chain();
  // A sole turned 20 degrees about its centre reaches 6.9 cm to the side (8 cm x sin 20 +
  // 4.4 cm x cos 20), so the turning steps land 3 cm wider than the stance, clear of the
  // support sole; at the nominal width every turn would overlap it and the robot could not turn.
  const double y = -r.stance_width;
  const double turn_y = y - 0.03;
  r.steps = {{0.06, y, 0},
             {0.03, y, 0},
             {-0.03, y, 0},
             {0.0, y - 0.04, 0},
             {0.0, turn_y, -20 * kDeg},
             {0.0, turn_y, 20 * kDeg},
             {0.04, turn_y, -20 * kDeg},
             {0.04, turn_y, 20 * kDeg},
             {0.04, y - 0.03, 0},
             {0.0, y, 0}};
  return r;
}

}  // namespace

Status validate(const RobotModel& r) {
  auto positive = [](double v) {
    return v > 0 && std::isfinite(v);
  };
  auto non_negative = [](double v) {
    return v >= 0 && std::isfinite(v);
  };
  if (!positive(r.foot_length) || !positive(r.foot_width) || !positive(r.stance_width)) {
    return make_error("robot '" + r.name + "': foot size and stance width must be positive");
  }
  if (!non_negative(r.step_over_height) || !non_negative(r.max_step_up) ||
      !non_negative(r.max_step_down) || !non_negative(r.max_foothold_spread) ||
      !positive(r.step_cycle_s)) {
    return make_error("robot '" + r.name +
                      "': limits must be non-negative and the step cycle positive");
  }
  if (r.steps.empty()) return make_error("robot '" + r.name + "': the step library is empty");
  for (const StepDelta& s : r.steps) {
    if (!std::isfinite(s.dx) || !std::isfinite(s.dy) || !std::isfinite(s.dtheta) || s.dy >= 0) {
      return make_error("robot '" + r.name +
                        "': every step must be finite with dy < 0 (left support: the right foot "
                        "lands to the right)");
    }
  }
  return ok_status();
}

Result<RobotModel> robot_preset(const std::string& name) {
  if (name == "hrp2") return hrp2();
  if (name == "nao") return nao();
  return make_error("unknown robot '" + name + "' (presets: hrp2, nao; or a robot YAML file)");
}

Result<RobotModel> load_robot(const std::string& name_or_path) {
  std::error_code ec;
  if (!std::filesystem::exists(name_or_path, ec)) return robot_preset(name_or_path);
  // A path that exists must be a regular text file (a directory would throw from the stream).
  auto text = read_text_file(name_or_path, kMaxYamlFileBytes);
  if (!text) return make_error(text.message() + " (a robot description YAML or a preset)");
  RobotModel r;
  try {
    const YAML::Node root = YAML::Load(*text);
    if (!root.IsMap()) {
      throw YAML::Exception(YAML::Mark::null_mark(), "not a mapping of robot fields");
    }
    auto need = [&](const char* key) {
      if (!root[key])
        throw YAML::Exception(YAML::Mark::null_mark(), std::string("missing field '") + key + "'");
      return root[key];
    };
    r.name = root["name"] ? root["name"].as<std::string>()
                          : std::filesystem::path(name_or_path).stem().string();
    r.foot_length = need("foot")["length"].as<double>();
    r.foot_width = need("foot")["width"].as<double>();
    r.stance_width = need("stance_width").as<double>();
    r.step_over_height = need("step_over_height").as<double>();
    r.max_step_up = need("max_step_up").as<double>();
    r.max_step_down = need("max_step_down").as<double>();
    r.max_foothold_spread = need("max_foothold_spread").as<double>();
    r.step_cycle_s = need("step_cycle_s").as<double>();
    if (const YAML::Node c = root["chain"]) {
      auto get = [&](const char* key, double& out) {
        if (c[key]) out = c[key].as<double>();
      };
      get("hip_width", r.chain.hip_width);
      get("thigh", r.chain.thigh);
      get("shin", r.chain.shin);
      get("ankle_height", r.chain.ankle_height);
      get("pelvis_height", r.chain.pelvis_height);
      double head_height = r.chain.pelvis_height + r.chain.pelvis_to_head.z();
      get("head_height", head_height);
      r.chain.pelvis_to_head.z() = head_height - r.chain.pelvis_height;
    } else {
      // HRP-2's proportions scaled by the foot length.
      const double k = r.foot_length / 0.24;
      const KinematicChain h = hrp2_chain();
      r.chain.hip_width = h.hip_width * k;
      r.chain.thigh = h.thigh * k;
      r.chain.shin = h.shin * k;
      r.chain.ankle_height = h.ankle_height * k;
      r.chain.pelvis_height = h.pelvis_height * k;
      r.chain.pelvis_to_head = h.pelvis_to_head * k;
      r.chain.limb_width = h.limb_width * k;
      r.chain.pelvis_size = h.pelvis_size * k;
      r.chain.torso_size = h.torso_size * k;
      r.chain.head_size = h.head_size * k;
    }
    for (const YAML::Node& s : need("steps")) {
      const auto v = s.as<std::vector<double>>();
      if (v.size() != 3) throw YAML::Exception(s.Mark(), "a step is [dx, dy, dtheta_deg]");
      r.steps.push_back({v[0], v[1], v[2] * kDeg});
    }
  } catch (const std::exception& e) {  // YAML::Exception, std::bad_alloc: nothing escapes
    return make_error(name_or_path + ": robot description: " + e.what());
  }
  STEPMAP_TRY(validate(r));
  return r;
}

double max_step_reach(const RobotModel& robot) {
  double reach = 0;
  for (const StepDelta& s : robot.steps) reach = std::max(reach, std::hypot(s.dx, s.dy));
  return reach;
}

StepBox step_library_box(const RobotModel& robot) {
  StepBox box;
  if (robot.steps.empty()) return box;
  box.lo = box.hi = robot.steps.front();
  for (const StepDelta& d : robot.steps) {
    box.lo = {std::min(box.lo.dx, d.dx), std::min(box.lo.dy, d.dy),
              std::min(box.lo.dtheta, d.dtheta)};
    box.hi = {std::max(box.hi.dx, d.dx), std::max(box.hi.dy, d.dy),
              std::max(box.hi.dtheta, d.dtheta)};
  }
  return box;
}

}  // namespace stepmap
