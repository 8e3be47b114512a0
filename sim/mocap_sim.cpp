#include "stepmap/sim/mocap_sim.h"

#include <cmath>
#include <limits>

#include "stepmap/sim/sensors.h"

namespace stepmap::sim {

MocapBody marker_tree(const std::string& name, const std::string& prefix, double height) {
  MocapBody body;
  body.name = name;
  const Eigen::Vector3d layout[4] = {
      {0.27, 0.04, 0.02}, {-0.14, 0.25, 0.05}, {-0.17, -0.21, 0.09}, {0.04, -0.08, 0.27}};
  for (int i = 0; i < 4; ++i) {
    body.marker_labels.push_back(prefix + "_" + std::to_string(i + 1));
    body.markers_in_body.push_back(layout[i] + Eigen::Vector3d(0, 0, height));
  }
  return body;
}

MocapTrial simulate_mocap(const std::vector<TrackedBody>& bodies, double duration_s,
                          const MocapSimOptions& o) {
  MocapTrial trial;
  trial.rate_hz = o.rate_hz;
  trial.first_frame = 1;
  for (const TrackedBody& b : bodies) {
    trial.labels.insert(trial.labels.end(), b.body.marker_labels.begin(),
                        b.body.marker_labels.end());
  }
  const std::size_t markers = trial.labels.size();
  const auto frames = static_cast<std::size_t>(std::floor(duration_s * o.rate_hz + 1e-9)) + 1;
  std::vector<std::size_t> occluded_until(markers, 0);
  const double start_probability = o.dropouts_per_second / o.rate_hz;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / o.rate_hz;
    trial.times.push_back(t + o.latency_s);
    std::size_t m = 0;
    for (const TrackedBody& b : bodies) {
      const Pose T = b.T_world_body(t);
      for (const Eigen::Vector3d& local : b.body.markers_in_body) {
        const std::uint64_t index = f * markers + m;
        if (f >= occluded_until[m] && hashed_uniform(o.seed, 1, index) < start_probability) {
          // An occlusion of exponentially distributed length.
          const double length =
              -o.mean_dropout_s * std::log(std::max(hashed_uniform(o.seed, 2, index), 1e-12));
          occluded_until[m] = f + 1 + static_cast<std::size_t>(length * o.rate_hz);
        }
        if (f < occluded_until[m]) {
          trial.positions.emplace_back(nan, nan, nan);
        } else {
          const Eigen::Vector3d noise(hashed_gaussian(o.seed, 3, 3 * index),
                                      hashed_gaussian(o.seed, 3, 3 * index + 1),
                                      hashed_gaussian(o.seed, 3, 3 * index + 2));
          trial.positions.push_back(T * local + o.noise_sigma_m * noise);
        }
        ++m;
      }
    }
  }
  return trial;
}

}  // namespace stepmap::sim
