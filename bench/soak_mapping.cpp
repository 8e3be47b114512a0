// stepmap_soak_mapping: a long mapping run for leaks (docs/PERFORMANCE.md, "Soak"). A recording's
// head camera and depth frames are read once, then replayed through one vulkan MapBuilder, frame
// after frame with growing indices, for as many frames as asked; every `sample` frames it prints
// the resident memory, the open file descriptors and the live Vulkan objects
// (runtime/live_objects.h). A process without leaks keeps all three flat after its warm-up.
//   stepmap_soak_mapping RECORDING [FRAMES [SAMPLE]]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "stepmap/core/depth_image.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/sensor_frames.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/runtime/live_objects.h"

using namespace stepmap;

namespace {

long resident_kib() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

long open_fds() {
  long n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n - 1;  // the iterator's own
}

struct Frame {
  ImageRGB8 image;
  DepthImage depth;
  Pose T_camera, T_depth;
  std::vector<BodyBox> body;
};

int fail(const std::string& what) {
  std::fprintf(stderr, "stepmap_soak_mapping: %s\n", what.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return fail("usage: stepmap_soak_mapping RECORDING [FRAMES [SAMPLE]]");
  const long total = argc > 2 ? std::atol(argv[2]) : 20000;
  const long sample = argc > 3 ? std::atol(argv[3]) : 1000;
  auto rec = open_recording(argv[1]);
  auto robot = load_robot("hrp2");
  if (!rec || !robot) return fail(!rec ? rec.message() : robot.message());
  localize::SensorFramesOptions options;
  options.robot = *robot;
  options.kinds = {"camera"};
  auto camera = localize::sensor_frames(*rec, options);
  options.kinds = {"depth"};
  auto depth = localize::sensor_frames(*rec, options);
  if (!camera || !depth) return fail(!camera ? camera.message() : depth.message());
  std::vector<Frame> frames;
  for (std::size_t f = 0; f < camera->frames.size() && f < depth->frames.size(); ++f) {
    const auto& c = camera->frames[f];
    const auto& d = depth->frames[f];
    auto image = read_image_rgb8(c.file);
    auto metres = read_depth_png16(d.file, depth->calibration.depth_scale);
    if (!image || !metres || !c.T_world_sensor || !d.T_world_sensor || !c.body) continue;
    frames.push_back({*image, *metres, *c.T_world_sensor, *d.T_world_sensor, *c.body});
  }
  if (frames.empty()) return fail("no usable frame in the recording");

  mapping::MapSettings settings;
  settings.grid = *grid_from_extent(-2, -2, 4, 4, 0.01);
  settings.classes = {ColourClass{"red", {40, 80, 175}, {140, 125, 255}, {255, 0, 0}}};
  settings.cameras = {{camera->calibration.camera, 0.03f}};
  mapping::RangeSensor range;
  range.camera = depth->calibration.camera;
  range.filters.steep_cos = 0.34f;
  settings.ranges = {range};
  auto builder = mapping::create_map_builder("vulkan", settings);
  if (!builder) return fail(builder.message());

  std::printf("frame,rss_kib,fds,vulkan_device_objects,vulkan_devices,ms_per_frame\n");
  auto t0 = std::chrono::steady_clock::now();
  for (long k = 1; k <= total; ++k) {
    const Frame& f = frames[static_cast<std::size_t>(k - 1) % frames.size()];
    const mapping::CameraInput image{0, f.image, f.T_camera};
    const mapping::RangeInput ranges{0, f.depth.metres, f.T_depth};
    mapping::MapFrame frame;
    frame.index = static_cast<std::uint32_t>(k);
    frame.body = f.body;
    frame.images = {&image, 1};
    frame.ranges = {&ranges, 1};
    mapping::MapRequest want;
    want.occupancy = want.heights = true;  // what the closed loop reads back every frame
    if (Status s = (*builder)->update(frame, want); !s) return fail(s.message());
    if (k % sample == 0 || k == 1) {
      const auto now = std::chrono::steady_clock::now();
      const double ms = std::chrono::duration<double, std::milli>(now - t0).count() /
                        static_cast<double>(k == 1 ? 1 : sample);
      t0 = now;
      const vk::LiveVulkanObjects live = vk::live_vulkan_objects();
      std::printf("%ld,%ld,%ld,%lld,%lld,%.1f\n", k, resident_kib(), open_fds(),
                  static_cast<long long>(live.device_objects), static_cast<long long>(live.devices),
                  ms);
      std::fflush(stdout);
    }
  }
  return 0;
}
