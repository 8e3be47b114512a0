// `stepmap eval overhead`: paper 001's localization trials, with and without the corrections.
#include "stepmap/apps/overhead.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "stepmap/apps/eval_overhead_scoring.h"
#include "stepmap/apps/exit_codes.h"
#include "stepmap/core/atomic_file.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/overhead.h"
#include "stepmap/sim/overhead_trials.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"

namespace stepmap::apps {

namespace {

// Whether the trial count and the two seed ranges are usable; what is wrong is logged.
bool options_usable(const EvalOverheadOptions& o) {
  if (o.trials == 0 || o.trials > 1000) {
    spdlog::error("--trials must be 1 .. 1000 per support foot");
    return false;
  }
  if (o.calibration_seed < o.seed + 2 * o.trials && o.seed < o.calibration_seed + 2 * o.trials) {
    spdlog::error("the calibration seeds {} .. {} overlap the evaluated {} .. {}",
                  o.calibration_seed, o.calibration_seed + 2 * o.trials - 1, o.seed,
                  o.seed + 2 * o.trials - 1);
    return false;
  }
  return true;
}

// The table on stdout, one row per variant beside paper 001's figures; its rows as JSON.
nlohmann::json print_table(const EvalOverheadOptions& o,
                           const std::vector<TrialError> (&errors)[kEvalVariantCount][2]) {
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
  for (std::size_t v = 0; v < kEvalVariantCount; ++v) {
    const VariantSummary summary = summarize_variant(kEvalVariants[v].name, errors[v]);
    const MeanSd(&support)[2] = summary.support;
    const MeanSd& heading = summary.heading;
    table.push_back(summary.row);
    char l[32], r[32], h[32];
    std::snprintf(l, sizeof l, "%.2f +- %.2f", support[0].mean, support[0].sd);
    std::snprintf(r, sizeof r, "%.2f +- %.2f", support[1].mean, support[1].sd);
    std::snprintf(h, sizeof h, "%.3f +- %.3f", heading.mean, heading.sd);
    std::printf("%-42s %-17s %-17s %-14s\n", kEvalVariants[v].name, l, r, h);
  }
  std::printf(
      "paper 001 (real NAO, Kinect): left support 16.82 +- 11.64, right support 15.45 +- "
      "9.20\n");
  return table;
}

}  // namespace

int run_eval_overhead(const EvalOverheadOptions& o) {
  if (!options_usable(o)) return kExitUsage;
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

  // [variant][support] -> per-trial errors
  std::vector<TrialError> errors[kEvalVariantCount][2];
  std::size_t refused = 0;
  nlohmann::json trials_json = nlohmann::json::array();
  for (std::uint32_t k = 0; k < 2 * o.trials; ++k) {
    const bool left = k < o.trials;
    const std::uint64_t seed = o.seed + k;
    auto trial = sim::overhead_trial(*scene, *robot, rays, truth_T_world_cam, seed, left);
    if (!trial) {
      spdlog::error("trial {}: {}", seed, trial.message());
      return kExitNotMet;
    }
    nlohmann::json tj{{"seed", seed}, {"support", left ? "left" : "right"}, {"t", trial->t}};
    for (std::size_t v = 0; v < kEvalVariantCount; ++v) {
      localize::StanceOptions options;
      options.parallax = kEvalVariants[v].parallax;
      options.correction = kEvalVariants[v].corrected ? &*correction : nullptr;
      auto e = localize::localize_stance(trial->image, camera, robot->chain, trial->encoders, left,
                                         options);
      if (!e) {
        spdlog::warn("trial {} ({}): {}", seed, kEvalVariants[v].name, e.message());
        if (v == 0) ++refused;
        continue;
      }
      const TrialError s = score_trial(*e, *trial);
      errors[v][left ? 0 : 1].push_back(s);
      tj[v == 0 ? "full" : (v == 1 ? "no_compliance" : "no_parallax")] = trial_error_json(s);
    }
    trials_json.push_back(tj);
  }

  const nlohmann::json table = print_table(o, errors);
  if (refused > 0) std::printf("%zu frames refused (see the warnings)\n", refused);
  if (!o.json.empty()) {
    const nlohmann::json report{{"table", table}, {"trials", trials_json}, {"refused", refused}};
    if (Status s = write_text_atomically(o.json, report.dump(2) + "\n"); !s) {
      spdlog::error("{}", s.message());
      return kExitEnvironment;
    }
  }
  return refused == 0 ? kExitOk : kExitNotMet;  // a refused frame fails the evaluation
}

}  // namespace stepmap::apps
