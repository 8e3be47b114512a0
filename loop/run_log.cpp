#include "stepmap/loop/run_log.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace stepmap::loop {

Result<RunLog> RunLog::open(const std::string& csv_path) {
  RunLog log;
  if (csv_path.empty()) return log;
  log.csv_.open(csv_path);
  if (!log.csv_) return make_error(csv_path + ": cannot write");
  log.csv_ << "step,t,foot,x,y,theta,planned_x,planned_y,planned_theta,clearance_m\n";
  return log;
}

void RunLog::add_step(std::uint32_t k, const Landing& s, const planner::Footstep& planned) {
  ++totals.steps;
  landings.push_back(s);
  if (!std::isnan(s.clearance_m)) {
    totals.min_clearance = std::min(totals.min_clearance, s.clearance_m);
    totals.collisions += s.clearance_m <= 0 ? 1 : 0;
  }
  if (!csv_.is_open()) return;
  csv_ << k << ',' << s.landed_at << ',' << (s.left ? "left" : "right") << ',' << s.x << ',' << s.y
       << ',' << s.yaw << ',' << planned.pose.x << ',' << planned.pose.y << ','
       << planned.pose.theta << ',';
  if (!std::isnan(s.clearance_m)) csv_ << s.clearance_m;  // empty where no truth is known
  csv_ << '\n';
  csv_.flush();
}

nlohmann::json RunLog::plan_json(const planner::PlanResult& plan) {
  return {{"status", planner::to_string(plan.status)},
          {"steps", plan.steps.size()},
          {"cost", plan.cost},
          {"bound", plan.bound},
          {"expansions", plan.expansions},
          {"time_ms", 1000 * plan.time_s},
          {"reused_steps", plan.reused_steps}};
}

Status RunLog::write_json(const std::string& path, nlohmann::json report) const {
  report["log"] = entries;
  report["schema"] = kSchema;
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    out << report.dump(2) << "\n";
    if (!out.flush()) {
      std::error_code ec;
      std::filesystem::remove(partial, ec);
      return make_error(path + ": cannot write");
    }
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) return make_error(path + ": " + ec.message());
  return ok_status();
}

}  // namespace stepmap::loop
