#pragma once
// What `stepmap eval overhead` compares and how it scores it: the localization variants (with
// and without each of paper 001's corrections), one trial's errors against the simulator's
// truth, and each variant's mean +- standard deviation over the trials, as the table prints them.
// Pure functions of their arguments: the same trials give the same figures.
#include <cstddef>
#include <iterator>
#include <nlohmann/json.hpp>
#include <vector>

#include "stepmap/localize/overhead.h"
#include "stepmap/sim/overhead_trials.h"

namespace stepmap::apps {

// A localization variant: which corrections it applies.
struct EvalVariant {
  const char* name;
  bool parallax, corrected;
};
// The full method first; the table and trials.json list the variants in this order.
inline constexpr EvalVariant kEvalVariants[] = {
    {"full (parallax + compliance correction)", true, true},
    {"without the compliance correction", true, false},
    {"without the parallax correction", false, true}};
inline constexpr std::size_t kEvalVariantCount = std::size(kEvalVariants);

struct TrialError {
  double foot_mm = 0;      // mean over both feet of the position error
  double support_mm = 0;   // the support foot's
  double swing_mm = 0;     // the other foot's
  double heading_deg = 0;  // |head heading error|
};

// The estimate's errors against the trial's truth (positions on the floor plane).
TrialError score_trial(const localize::StanceEstimate& e, const sim::OverheadTrial& t);

// A trial's errors as trials.json holds them.
nlohmann::json trial_error_json(const TrialError& s);

struct MeanSd {
  double mean = 0, sd = 0;
};
// The sample mean and standard deviation (0 with fewer than two values; both 0 with none).
MeanSd mean_sd(const std::vector<double>& v);

// One variant over its trials: the foot error per support foot (left, right), the heading error
// over both, and the table's JSON row.
struct VariantSummary {
  MeanSd support[2], heading;
  nlohmann::json row;
};
// `errors` holds the variant's trials per support foot (left, right).
VariantSummary summarize_variant(const char* name, const std::vector<TrialError> (&errors)[2]);

}  // namespace stepmap::apps
