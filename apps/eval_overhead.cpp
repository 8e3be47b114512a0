// `stepmap eval overhead`: paper 001's localization trials, with and without the corrections.
#include "apps/overhead.h"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <vector>

#include "apps/exit_codes.h"
#include "core/pose.h"
#include "core/robot_model.h"
#include "localize/overhead.h"
#include "sim/overhead_trials.h"
#include "sim/scene.h"
#include "sim/sensors.h"

namespace stepmap::apps {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct TrialError {
  double foot_mm = 0;      // mean over both feet of the position error
  double support_mm = 0;   // the support foot's
  double swing_mm = 0;     // the other foot's
  double heading_deg = 0;  // |head heading error|
};

TrialError score(const localize::StanceEstimate& e, const sim::OverheadTrial& t) {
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

struct MeanSd {
  double mean = 0, sd = 0;
};
MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x / static_cast<double>(v.size());
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(m.sd / static_cast<double>(v.size() - 1)) : 0.0;
  return m;
}

}  // namespace

int run_eval_overhead(const EvalOverheadOptions& o) {
  if (o.trials == 0 || o.trials > 1000) {
    spdlog::error("--trials must be 1 .. 1000 per support foot");
    return kExitUsage;
  }
  if (o.calibration_seed < o.seed + 2 * o.trials && o.seed < o.calibration_seed + 2 * o.trials) {
    spdlog::error("the calibration seeds {} .. {} overlap the evaluated {} .. {}",
                  o.calibration_seed, o.calibration_seed + 2 * o.trials - 1, o.seed,
                  o.seed + 2 * o.trials - 1);
    return kExitUsage;
  }
  auto scene = sim::load_scene("overhead");
  auto robot = load_robot("nao");
  if (!scene || !robot || !scene->overhead) {
    spdlog::error("the embedded overhead scene or the nao preset is missing");
    return kExitEnvironment;
  }
  const CameraModel truth_camera = sim::overhead_camera_model();
  const Pose truth_T_world_cam = sim::overhead_camera_pose(*scene->overhead);
  auto set_up = set_up_overhead_camera(truth_camera, truth_T_world_cam, o.true_calibration);
  if (!set_up) {
    spdlog::error("{}", set_up.message());
    return kExitNotMet;
  }
  const localize::OverheadCamera camera = *set_up;
  const sim::CameraRays rays = sim::make_camera_rays(truth_camera, 2);

  auto trial_at = [&](std::uint64_t seed, bool left) {
    return sim::overhead_trial(*scene, *robot, rays, truth_T_world_cam, seed, left);
  };
  // The compliance correction, from trials of other seeds with their truth.
  auto correction = calibrate_compliance(*scene, *robot, camera, rays, truth_T_world_cam,
                                         o.calibration_seed, o.trials);
  if (!correction) {
    spdlog::error("{}", correction.message());
    return kExitNotMet;
  }
  if (!o.correction_out.empty()) {
    if (auto w = localize::write_foot_correction(o.correction_out, *correction); !w) {
      spdlog::error("{}", w.message());
      return kExitEnvironment;
    }
  }

  struct Variant {
    const char* name;
    bool parallax, corrected;
  };
  const Variant variants[] = {{"full (parallax + compliance correction)", true, true},
                              {"without the compliance correction", true, false},
                              {"without the parallax correction", false, true}};
  constexpr std::size_t kVariants = std::size(variants);
  // [variant][support] -> per-trial errors
  std::vector<TrialError> errors[kVariants][2];
  std::size_t refused = 0;
  nlohmann::json trials_json = nlohmann::json::array();
  for (std::uint32_t k = 0; k < 2 * o.trials; ++k) {
    const bool left = k < o.trials;
    const std::uint64_t seed = o.seed + k;
    auto trial = trial_at(seed, left);
    if (!trial) {
      spdlog::error("trial {}: {}", seed, trial.message());
      return kExitNotMet;
    }
    nlohmann::json tj{{"seed", seed}, {"support", left ? "left" : "right"}, {"t", trial->t}};
    for (std::size_t v = 0; v < kVariants; ++v) {
      localize::StanceOptions options;
      options.parallax = variants[v].parallax;
      options.correction = variants[v].corrected ? &*correction : nullptr;
      auto e = localize::localize_stance(trial->image, camera, robot->chain, trial->encoders, left,
                                         options);
      if (!e) {
        spdlog::warn("trial {} ({}): {}", seed, variants[v].name, e.message());
        if (v == 0) ++refused;
        continue;
      }
      const TrialError s = score(*e, *trial);
      errors[v][left ? 0 : 1].push_back(s);
      tj[v == 0 ? "full" : (v == 1 ? "no_compliance" : "no_parallax")] = {
          {"foot_mm", s.foot_mm},
          {"support_mm", s.support_mm},
          {"swing_mm", s.swing_mm},
          {"heading_deg", s.heading_deg}};
    }
    trials_json.push_back(tj);
  }

  std::printf(
      "overhead localization, %u trials per support foot (seeds %llu..%llu; compliance "
      "correction from seeds %llu..%llu)%s\n",
      o.trials, static_cast<unsigned long long>(o.seed),
      static_cast<unsigned long long>(o.seed + 2 * o.trials - 1),
      static_cast<unsigned long long>(o.calibration_seed),
      static_cast<unsigned long long>(o.calibration_seed + 2 * o.trials - 1),
      o.true_calibration ? ", the simulator's camera calibration" : "");
  std::printf("foot position error [mm], mean +- sd over both feet; heading [deg]\n");
  std::printf("%-42s %-17s %-17s %-14s\n", "variant", "left support", "right support", "heading");
  nlohmann::json table = nlohmann::json::array();
  for (std::size_t v = 0; v < kVariants; ++v) {
    MeanSd support[2], heading;
    std::vector<double> headings;
    nlohmann::json row{{"variant", variants[v].name}};
    for (std::size_t s = 0; s < 2; ++s) {
      std::vector<double> feet, support_foot, swing_foot;
      for (const TrialError& e : errors[v][s]) {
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
    heading = mean_sd(headings);
    row["heading_deg_mean"] = heading.mean;
    row["heading_deg_sd"] = heading.sd;
    table.push_back(row);
    char l[32], r[32], h[32];
    std::snprintf(l, sizeof l, "%.2f +- %.2f", support[0].mean, support[0].sd);
    std::snprintf(r, sizeof r, "%.2f +- %.2f", support[1].mean, support[1].sd);
    std::snprintf(h, sizeof h, "%.3f +- %.3f", heading.mean, heading.sd);
    std::printf("%-42s %-17s %-17s %-14s\n", variants[v].name, l, r, h);
  }
  std::printf(
      "paper 001 (real NAO, Kinect): left support 16.82 +- 11.64, right support 15.45 +- "
      "9.20\n");
  if (refused > 0) std::printf("%zu frames refused (see the warnings)\n", refused);
  if (!o.json.empty()) {
    std::ofstream out(o.json);
    out << nlohmann::json{{"table", table}, {"trials", trials_json}, {"refused", refused}}.dump(2)
        << "\n";
    if (!out) {
      spdlog::error("{}: cannot write", o.json);
      return kExitEnvironment;
    }
  }
  return refused == 0 ? kExitOk : kExitNotMet;  // a refused frame fails the evaluation
}

}  // namespace stepmap::apps
