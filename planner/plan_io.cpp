#include "stepmap/planner/plan_io.h"

#include "stepmap/core/atomic_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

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

ImageRGB8 draw_plan(const Terrain& terrain, const RobotModel& robot, const PlanResult& plan,
                    const Stance& goal) {
  const GridSpec& g = terrain.primary_grid();
  // At least 4 px per 10 cm so feet are visible, at most 2000 px on a side.
  const double px_per_m =
      std::clamp(std::min(2000.0 / g.width_m(), 2000.0 / g.height_m()), 40.0, 400.0);
  const int w = std::max(1, static_cast<int>(g.width_m() * px_per_m));
  const int h = std::max(1, static_cast<int>(g.height_m() * px_per_m));
  cv::Mat img(h, w, CV_8UC3);
  const HeightMap* hm = terrain.heights();
  double hmax = 0.0;
  if (hm) {
    for (float v : hm->height) {
      if (std::isfinite(v)) hmax = std::max(hmax, double(v));
    }
  }
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const std::uint32_t i = std::min<std::uint32_t>(
          g.width - 1, static_cast<std::uint32_t>(c / px_per_m / g.resolution));
      const std::uint32_t j = std::min<std::uint32_t>(
          g.height - 1, static_cast<std::uint32_t>((h - 1 - r) / px_per_m / g.resolution));
      cv::Vec3b colour(128, 128, 128);
      if (terrain.occupancy()) {
        const std::int8_t v = terrain.occupancy()->at(i, j);
        colour = v < 0     ? cv::Vec3b(128, 128, 128)
                 : v >= 50 ? cv::Vec3b(20, 20, 20)
                           : cv::Vec3b(245, 245, 245);
      } else if (hm) {
        const float v = hm->at(i, j);
        const auto k = static_cast<std::uint8_t>(
            std::isfinite(v) ? 60 + 190 * (hmax > 0 ? v / hmax : 0) : 128);
        colour = std::isfinite(v) ? cv::Vec3b(k, k, k) : cv::Vec3b(90, 60, 60);
      }
      img.at<cv::Vec3b>(r, c) = colour;  // RGB order: converted at write time
    }
  }
  auto to_px = [&](const Vec2& v) {
    return cv::Point(static_cast<int>((v.x - g.x0) * px_per_m),
                     static_cast<int>(h - 1 - (v.y - g.y0) * px_per_m));
  };
  auto draw_foot = [&](const FootPose& f, Foot side, bool filled,
                       const cv::Scalar& colour_override) {
    const auto corners = foot_corners(f, robot.foot_length, robot.foot_width);
    std::vector<cv::Point> poly;
    for (const Vec2& v : corners) poly.push_back(to_px(v));
    const cv::Scalar colour = colour_override[0] >= 0 ? colour_override
                              : side == Foot::Left    ? cv::Scalar(40, 90, 230)
                                                      : cv::Scalar(220, 40, 40);
    if (filled) {
      cv::fillConvexPoly(img, poly, colour, cv::LINE_AA);
    } else {
      cv::polylines(img, poly, true, colour, 1, cv::LINE_AA);
    }
  };
  const cv::Scalar none(-1, -1, -1);
  for (Foot f : {Foot::Left, Foot::Right})
    draw_foot(goal.foot(f), f, false, cv::Scalar(30, 170, 60));
  for (Foot f : {Foot::Left, Foot::Right})
    draw_foot(plan.start.foot(f), f, true, cv::Scalar(30, 170, 60));
  for (const Footstep& s : plan.steps) draw_foot(s.pose, s.foot, false, none);
  ImageRGB8 out(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h));
  std::copy(img.data, img.data + out.pixels.size(), out.pixels.begin());
  return out;
}

}  // namespace stepmap::planner
