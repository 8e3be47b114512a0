#include "stepmap/apps/eval_overhead_scoring.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <utility>

#include "stepmap/core/pose.h"

namespace stepmap::apps {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

TrialError score_trial(const localize::StanceEstimate& e, const sim::OverheadTrial& t) {
  TrialError s;
  const double l = (e.feet.left.translation() - t.left_foot.translation()).head<2>().norm();
  const double r = (e.feet.right.translation() - t.right_foot.translation()).head<2>().norm();
  s.foot_mm = 500 * (l + r);
  s.support_mm = 1000 * (t.left_support ? l : r);
  s.swing_mm = 1000 * (t.left_support ? r : l);
  s.heading_deg = std::abs(std::remainder(yaw_of(e.T_world_head) - yaw_of(t.T_world_head),
                                          2 * std::numbers::pi)) /
                  kDeg;
  return s;
}

nlohmann::json trial_error_json(const TrialError& s) {
  return {{"foot_mm", s.foot_mm},
          {"support_mm", s.support_mm},
          {"swing_mm", s.swing_mm},
          {"heading_deg", s.heading_deg}};
}

MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x / static_cast<double>(v.size());
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(m.sd / static_cast<double>(v.size() - 1)) : 0.0;
  return m;
}

VariantSummary summarize_variant(const char* name, const std::vector<TrialError> (&errors)[2]) {
  VariantSummary out;
  MeanSd(&support)[2] = out.support;
  std::vector<double> headings;
  nlohmann::json row{{"variant", name}};
  for (std::size_t s = 0; s < 2; ++s) {
    std::vector<double> feet, support_foot, swing_foot;
    for (const TrialError& e : errors[s]) {
      feet.push_back(e.foot_mm);
      support_foot.push_back(e.support_mm);
      swing_foot.push_back(e.swing_mm);
      headings.push_back(e.heading_deg);
    }
    support[s] = mean_sd(feet);
    const MeanSd a = mean_sd(support_foot), b = mean_sd(swing_foot);
    row[s == 0 ? "left_support" : "right_support"] = {{"trials", feet.size()},
                                                      {"foot_mm_mean", support[s].mean},
                                                      {"foot_mm_sd", support[s].sd},
                                                      {"support_foot_mm_mean", a.mean},
                                                      {"swing_foot_mm_mean", b.mean}};
  }
  out.heading = mean_sd(headings);
  row["heading_deg_mean"] = out.heading.mean;
  row["heading_deg_sd"] = out.heading.sd;
  out.row = std::move(row);
  return out;
}

}  // namespace stepmap::apps
