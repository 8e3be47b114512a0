// overhead/localize: paper 001's footstep localization of one 640 x 480 overhead frame (dark-blob
// labelling over the whole image, intensity-weighted centroids, the layout match, eq. 5, the leg
// chain and the correction), in frames per second. overhead/find_dark_blobs: the image pass alone,
// the part that scales with the image.
#include <benchmark/benchmark.h>

#include "stepmap/core/robot_model.h"
#include "stepmap/localize/overhead.h"
#include "stepmap/sim/overhead_trials.h"
#include "stepmap/sim/scene.h"
#include "stepmap/sim/sensors.h"

namespace stepmap::bench {

namespace {

struct OverheadSetup {
  RobotModel robot;
  localize::OverheadCamera camera;
  sim::OverheadTrial trial;
};

const OverheadSetup& overhead_setup() {
  static const OverheadSetup setup = [] {
    OverheadSetup s;
    const sim::Scene scene = *sim::load_scene("overhead");
    s.robot = *load_robot("nao");
    s.camera = {sim::overhead_camera_model(), sim::overhead_camera_pose(*scene.overhead)};
    s.trial = *sim::overhead_trial(scene, s.robot, sim::make_camera_rays(s.camera.camera, 2),
                                   s.camera.T_world_cam, 7, true);
    return s;
  }();
  return setup;
}

void BM_OverheadLocalize(benchmark::State& state) {
  const OverheadSetup& s = overhead_setup();
  localize::FootCorrection correction;
  for (auto& support : correction.offset) {
    for (auto& o : support) o = Eigen::Vector3d(0.001, -0.001, 0.0);
  }
  localize::StanceOptions options;
  options.correction = &correction;
  for (auto _ : state) {
    auto e = localize::localize_stance(s.trial.image, s.camera, s.robot.chain, s.trial.encoders,
                                       s.trial.left_support, options);
    if (!e) {
      state.SkipWithError(e.message().c_str());
      return;
    }
    benchmark::DoNotOptimize(e->feet.left);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OverheadLocalize)->Name("overhead/localize")->Unit(benchmark::kMillisecond);

void BM_OverheadDarkBlobs(benchmark::State& state) {
  const OverheadSetup& s = overhead_setup();
  for (auto _ : state) {
    auto blobs = localize::find_dark_blobs(s.trial.image, {});
    benchmark::DoNotOptimize(blobs.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OverheadDarkBlobs)->Name("overhead/find_dark_blobs")->Unit(benchmark::kMillisecond);

}  // namespace

}  // namespace stepmap::bench
