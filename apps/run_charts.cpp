#include "stepmap/apps/run_charts.h"

#include <algorithm>
#include <array>
#include <filesystem>
#include <utility>

#include "stepmap/apps/python_charts.h"

namespace stepmap::apps {

namespace {

using nlohmann::json;

// The stages in the loop's order; others follow by name.
constexpr std::array<const char*, 4> kStageOrder = {"render", "localize", "maps", "plan"};
// The plan statuses in the planner's order (planner::to_string); others follow by name.
constexpr std::array<const char*, 3> kStatusOrder = {"found", "partial", "no plan"};

template <std::size_t N>
std::size_t rank(const std::array<const char*, N>& order, const std::string& name) {
  for (std::size_t i = 0; i < N; ++i)
    if (name == order[i]) return i;
  return N;
}

// `names` in `order`, the others after them by name.
template <std::size_t N>
void sort_by(std::vector<std::string>& names, const std::array<const char*, N>& order) {
  std::sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
    const std::size_t ra = rank(order, a), rb = rank(order, b);
    return ra != rb ? ra < rb : a < b;
  });
}

void add_name(std::vector<std::string>& names, const std::string& name) {
  if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
}

// The entry's field `key` when it is a number, else null.
json number_at(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it != object.end() && it->is_number() ? *it : json(nullptr);
}

// The field `key` when it is a string, else empty.
std::string string_at(const json& object, const char* key) {
  if (!object.is_object()) return "";
  const auto it = object.find(key);
  return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

bool has_k(const json& entry) {
  return entry.is_object() && number_at(entry, "k").is_number();
}

json series(const std::string& label, json values) {
  return {{"label", label}, {"values", std::move(values)}};
}

json panel(const std::string& ylabel, const std::string& kind, json all_series,
           const std::string& empty) {
  return {{"ylabel", ylabel},        {"kind", kind},
          {"yscale", "linear"},      {"series", std::move(all_series)},
          {"hlines", json::array()}, {"empty", empty}};
}

// What every chart of the run shares: its title, the x axis over all the stance changes, and
// the experimenter's events.
json chart(const json& log, const std::string& title, const std::string& what, json x) {
  json events = json::array();
  double k_min = 0, k_max = 0;
  bool any = false;
  for (const json& e : log) {
    if (!has_k(e)) continue;
    const double k = e["k"].get<double>();
    k_min = any ? std::min(k_min, k) : k;
    k_max = any ? std::max(k_max, k) : k;
    any = true;
    if (e.contains("event") && e["event"].is_string())
      events.push_back({{"x", e["k"]}, {"label", e["event"]}});
  }
  return {{"title", title + ": " + what},
          {"xlabel", "stance change k"},
          {"x", std::move(x)},
          {"xlim", {k_min - 0.5, k_max + 0.5}},
          {"events", std::move(events)},
          {"panels", json::array()}};
}

RunChart stages_chart(const json& log, const std::string& title) {
  std::vector<std::string> stages;
  for (const json& e : log) {
    if (!has_k(e) || !e.contains("stage_ms") || !e["stage_ms"].is_object()) continue;
    for (const auto& [name, ms] : e["stage_ms"].items())
      if (ms.is_number()) add_name(stages, name);
  }
  sort_by(stages, kStageOrder);
  json x = json::array(), all = json::array();
  std::vector<json> values(stages.size(), json::array());
  for (const json& e : log) {
    if (!has_k(e) || !e.contains("stage_ms") || !e["stage_ms"].is_object()) continue;
    x.push_back(e["k"]);
    for (std::size_t s = 0; s < stages.size(); ++s)
      values[s].push_back(number_at(e["stage_ms"], stages[s].c_str()));
  }
  for (std::size_t s = 0; s < stages.size(); ++s) all.push_back(series(stages[s], values[s]));
  std::string names;
  for (const std::string& s : stages) names += (names.empty() ? "" : ", ") + s;
  RunChart c{"charts_stages.png",
             "The wall time of each stage at every stance change, stacked [ms]" +
                 (names.empty() ? std::string(" (none in the log)") : ": " + names),
             chart(log, title, "time per stage", std::move(x))};
  c.series["panels"].push_back(
      panel("wall time [ms]", "stacked", std::move(all), "no stage times in the log"));
  return c;
}

RunChart plans_chart(const json& log, const std::string& title) {
  std::vector<std::string> statuses;
  for (const json& e : log)
    if (has_k(e) && e.contains("plan") && !string_at(e["plan"], "status").empty())
      add_name(statuses, string_at(e["plan"], "status"));
  sort_by(statuses, kStatusOrder);
  json x = json::array(), steps = json::array(), reused = json::array();
  std::vector<json> expansions(statuses.size(), json::array());
  for (const json& e : log) {
    if (!has_k(e) || !e.contains("plan") || !e["plan"].is_object()) continue;
    const json& p = e["plan"];
    x.push_back(e["k"]);
    const std::string status = string_at(p, "status");
    for (std::size_t s = 0; s < statuses.size(); ++s)
      expansions[s].push_back(status == statuses[s] ? number_at(p, "expansions") : json());
    steps.push_back(number_at(p, "steps"));
    reused.push_back(number_at(p, "reused_steps"));
  }
  json by_status = json::array();
  for (std::size_t s = 0; s < statuses.size(); ++s)
    by_status.push_back(series("plan " + statuses[s], expansions[s]));
  RunChart c{"charts_plans.png",
             "Every replan: the search's expansions, coloured by the plan's status (a log axis "
             "above 10), and the steps of the plan with those reused from the plan before it",
             chart(log, title, "expansions and reuse per replan", std::move(x))};
  json expansions_panel = panel("expansions", "stacked", std::move(by_status), "no replans");
  expansions_panel["yscale"] = "symlog";
  c.series["panels"].push_back(std::move(expansions_panel));
  c.series["panels"].push_back(
      panel("steps", "lines",
            json::array({series("steps in the plan", std::move(steps)),
                         series("steps reused from the previous plan", std::move(reused))}),
            "no replans"));
  return c;
}

RunChart clearance_chart(const json& log, const std::string& title) {
  json x = json::array(), left = json::array(), right = json::array();
  for (const json& e : log) {
    if (!has_k(e) || !e.contains("step") || !e["step"].is_object()) continue;
    const json clearance = number_at(e["step"], "clearance_m");
    if (!clearance.is_number()) continue;
    const json cm = 100 * clearance.get<double>();
    const bool is_left = string_at(e["step"], "foot") == "left";
    x.push_back(e["k"]);
    left.push_back(is_left ? cm : json());
    right.push_back(is_left ? json() : cm);
  }
  RunChart c{"charts_clearance.png",
             "Every step: the clearance of the sole that landed to the nearest true obstacle "
             "footprint [cm]; at or below the red line it stands on an obstacle",
             chart(log, title, "clearance of each landing", std::move(x))};
  json p = panel(
      "clearance [cm]", "points",
      json::array({series("left sole", std::move(left)), series("right sole", std::move(right))}),
      "no clearance in the log (no truth known)");
  p["hlines"].push_back({{"y", 0}, {"label", "0 cm: on an obstacle"}});
  c.series["panels"].push_back(std::move(p));
  return c;
}

}  // namespace

std::vector<RunChart> run_charts(const json& log, const std::string& title) {
  static const json kNoLog = json::array();
  const json& entries = log.is_array() ? log : kNoLog;
  return {stages_chart(entries, title), plans_chart(entries, title),
          clearance_chart(entries, title)};
}

RunChartsDrawn draw_run_charts(const std::string& folder, const json& log,
                               const std::string& title) {
  RunChartsDrawn out;
  const auto tools = find_chart_tools("run_chart.py");
  if (!tools) {
    out.missing = "No charts: " + tools.message();
    return out;
  }
  const std::vector<RunChart> charts = run_charts(log, title);
  std::vector<ChartJob> jobs;
  for (const RunChart& c : charts)
    jobs.push_back({c.series, (std::filesystem::path(folder) / c.file).string()});
  const std::vector<std::string> failures = draw_charts(*tools, jobs);
  for (const RunChart& c : charts) {
    if (std::filesystem::exists(std::filesystem::path(folder) / c.file))
      out.drawn.emplace_back(c.file, c.caption);
  }
  std::string failed;
  for (const std::string& f : failures) failed += (failed.empty() ? "" : "; ") + f;
  if (!failed.empty())
    out.missing = (out.drawn.empty() ? "No charts: " : "Some charts are missing: ") + failed;
  return out;
}

}  // namespace stepmap::apps
