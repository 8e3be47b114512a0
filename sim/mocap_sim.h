#pragma once
// A simulated optical motion-capture system (paper 000 used a 240 Hz one): rigid bodies of four
// markers in a non-symmetric layout at least 15 cm from their centroid, sampled at the system's
// rate with Gaussian marker noise, occlusion dropouts, and its own clock (stamps = true time +
// latency), so sensor and mocap timestamps disagree as on a real set-up.
#include <functional>
#include <string>
#include <vector>

#include "stepmap/core/mocap.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/pose.h"

namespace stepmap::sim {

// Four markers, distinct distances from their centroid (all >= 15 cm), not coplanar, mounted
// `height` above the body origin. `prefix` names them prefix_1..prefix_4.
MocapBody marker_tree(const std::string& name, const std::string& prefix, double height = 0.0);

struct TrackedBody {
  MocapBody body;
  std::function<Pose(double)> T_world_body;  // at true time t
};

struct MocapSimOptions {
  double rate_hz = 240;
  double noise_sigma_m = 0.0005;     // per coordinate
  double dropouts_per_second = 0.3;  // per marker: how often an occlusion starts
  double mean_dropout_s = 0.04;
  double latency_s = 0.008;  // mocap stamps lag true time by this much
  std::uint64_t seed = 1;
};

// Frames at true times k / rate for k = 0.. while k / rate <= duration; stamps carry the latency.
MocapTrial simulate_mocap(const std::vector<TrackedBody>& bodies, double duration_s,
                          const MocapSimOptions& options = {});

}  // namespace stepmap::sim
