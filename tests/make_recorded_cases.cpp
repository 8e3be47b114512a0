// stepmap_make_recorded_cases: the recorded conformance cases (conformance/cases/*.case) from a
// `stepmap sim` recording, as `map camera` and `map depth` would take its frames: the head
// camera's second frame warped onto a 3 m floor grid at 1 cm; the ToF's second frame with the
// flying-pixel and steep-surface filters and the robot's own boxes (and its offset mask, when its
// calibration has one), for the point kernel and the scatter; both ToF frames' points merged into a
// 4 m map and filtered, for the merge and the median. The cases hold inputs only: `stepmap
// conformance` runs the kernel and the reference on them.
//   stepmap sim --scene lab --frames 2 --seed 8 --out REC
//   stepmap_make_recorded_cases REC conformance/cases
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "stepmap/conformance/case_file.h"
#include "stepmap/conformance/depth_points.h"
#include "stepmap/conformance/merge_heights.h"
#include "stepmap/conformance/warp_ground.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/depth_rays.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/sensor_frames.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

// The recorded cases' seed: none was drawn; the number names the recording's frame.
constexpr std::uint64_t kFrame = 1;

int fail(const std::string& what) {
  std::fprintf(stderr, "make_recorded_cases: %s\n", what.c_str());
  return 1;
}

Result<localize::SensorFrames> frames_of(const Recording& rec, const std::string& kind) {
  localize::SensorFramesOptions options;
  options.kinds = {kind};
  auto robot = load_robot("hrp2");
  if (!robot) return robot.error();
  options.robot = *robot;
  return localize::sensor_frames(rec, options);
}

Result<conformance::CaseFile> camera_case(const Recording& rec) {
  auto cam = frames_of(rec, "camera");
  if (!cam) return cam.error();
  if (cam->frames.size() <= kFrame) return make_error("the camera has too few frames");
  const auto& f = cam->frames[kFrame];
  if (!f.T_world_sensor) return make_error("camera frame: " + f.T_world_sensor.message());
  auto image = read_image_rgb8(f.file);
  if (!image) return image.error();
  conformance::WarpCase c;
  c.camera = cam->calibration.camera;
  c.T_world_cam = *f.T_world_sensor;
  c.image = std::move(*image);
  // 3 m at 1 cm, centred where the optical axis meets the floor.
  const Eigen::Vector3d o = c.T_world_cam.translation(), axis = c.T_world_cam.linear().col(2);
  const Eigen::Vector3d hit = o - (o.z() / axis.z()) * axis;
  c.grid = *grid_from_extent(hit.x() - 1.5, hit.y() - 1.5, 3, 3, 0.01);
  return conformance::warp_ground_case_file(c, std::nullopt, kFrame);
}

// The ToF's frames as `map depth` takes them (its defaults for a ToF), on a 4 m grid at 1 cm
// around the sensor.
Result<std::vector<conformance::DepthCase>> tof_cases(const Recording& rec) {
  auto tof = frames_of(rec, "tof");
  if (!tof) return tof.error();
  std::vector<float> offsets;
  float near = 0.3f, far = 7.5f;
  if (!tof->calibration.offset_mask.empty()) {
    auto mask = read_depth_tiff((tof->calibration_dir / tof->calibration.offset_mask).string());
    if (!mask) return mask.error();
    offsets = std::move(mask->metres);
    for (float& v : offsets)
      if (!std::isfinite(v)) v = 0.0f;
    near = std::max(near, static_cast<float>(tof->calibration.offset_valid_near));
    far = std::min(far, static_cast<float>(tof->calibration.offset_valid_far));
  }
  std::vector<conformance::DepthCase> cases;
  for (const auto& f : tof->frames) {
    if (!f.T_world_sensor || !f.body) return make_error("ToF frame without a pose or body");
    auto depth = read_depth_tiff(f.file);
    if (!depth) return depth.error();
    conformance::DepthCase c;
    c.camera = tof->calibration.camera;
    c.kind = DepthKind::kRadial;
    c.rays = depth_ray_table(c.camera, c.kind);
    c.depth = std::move(depth->metres);
    c.offsets = offsets;
    c.T_world_cam = *f.T_world_sensor;
    c.near = near;
    c.far = far;
    c.filters.flying_jump = 0.03f;
    c.filters.steep_cos = static_cast<float>(std::cos(70 * std::numbers::pi / 180));
    c.filters.body_margin = 0.03f;
    c.body = *f.body;
    c.surface = true;
    const Eigen::Vector3d o = c.T_world_cam.translation();
    c.grid = *grid_from_extent(std::round(o.x()) - 2, std::round(o.y()) - 2, 4, 4, 0.01);
    cases.push_back(std::move(c));
  }
  if (cases.size() <= kFrame) return make_error("the ToF has too few frames");
  return cases;
}

conformance::CaseFile height_case(const std::vector<conformance::DepthCase>& frames) {
  conformance::HeightCase h;
  h.grid = frames[kFrame].grid;
  h.cumulative = false;
  h.radius = 1;
  h.min_known = 5;
  for (std::size_t k = 0; k <= kFrame; ++k) {
    const auto& c = frames[k];
    std::vector<reference::Point4> points;
    reference::depth_points(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far, points,
                            c.filters, c.camera.width, c.body);
    h.frames.push_back(std::move(points));
  }
  conformance::CaseFile f;
  f.seed = kFrame;
  conformance::put_height_case(f, h);
  return f;
}

int run(const std::string& recording, const fs::path& out) {
  auto rec = open_recording(recording);
  if (!rec) return fail(rec.message());
  auto camera = camera_case(*rec);
  if (!camera) return fail(camera.message());
  auto tof = tof_cases(*rec);
  if (!tof) return fail(tof.message());
  std::vector<std::pair<std::string, conformance::CaseFile>> files = {{"lab_head_camera", *camera}};
  for (const char* kernel : {"depth_points", "scatter_max_heights"}) {
    files.emplace_back("lab_tof",
                       conformance::depth_case_file(kernel, (*tof)[kFrame],
                                                    kernels::ScatterRequest::Portable, kFrame));
  }
  for (const char* kernel : {"merge_heights", "median_heights"}) {
    conformance::CaseFile f = height_case(*tof);
    f.kernel = kernel;
    files.emplace_back("lab_tof_2_frames", std::move(f));
  }
  fs::create_directories(out);
  for (const auto& [stem, file] : files) {
    const fs::path path = out / (file.kernel + "-" + stem + ".case");
    if (Status s = conformance::write_case_file(path.string(), file); !s.ok())
      return fail(s.message());
    std::printf("wrote %s\n", path.string().c_str());
  }
  return 0;
}

}  // namespace
}  // namespace stepmap

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: stepmap_make_recorded_cases RECORDING OUT_DIR\n");
    return 2;
  }
  return stepmap::run(argv[1], argv[2]);
}
