#include "stepmap/conformance/warp_ground.h"

#include <algorithm>
#include <cmath>

#include "stepmap/conformance/case_codec.h"
#include "stepmap/core/file_checks.h"
#include "stepmap/core/image.h"
#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/reference/warp_ground.h"
#include "stepmap/runtime/context.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/submit_frame.h"

namespace stepmap::conformance {

namespace {

constexpr std::uint32_t kFrame = 5;

std::string config_label(const std::optional<kernels::WarpGroundConfig>& config) {
  if (!config) return "default";
  return std::to_string(config->workgroup_x) + "x" + std::to_string(config->workgroup_y) +
         (config->image_layout == kernels::WarpImageLayout::kRgbx8 ? " rgbx8" : " rgb8");
}

// Runs kernel and reference on `c` and judges the result; keeps the case when asked.
CaseResult judge(vk::Context& ctx, const WarpCase& c,
                 const std::optional<kernels::WarpGroundConfig>& config, std::uint64_t seed,
                 const RunOptions& options) {
  CaseResult r;
  r.kernel = "warp_ground";
  r.seed = seed;
  r.description = "grid " + std::to_string(c.grid.width) + "x" + std::to_string(c.grid.height) +
                  ", camera " + std::to_string(c.camera.width) + "x" +
                  std::to_string(c.camera.height) + ", config " + config_label(config);
  auto ref = run_warp_reference(c, kFrame);
  if (!ref) {
    r.error = "reference: " + ref.message();
    return r;
  }
  auto got = run_warp_kernel(ctx, c, kFrame, config);
  if (!got) {
    r.error = got.message();
    return r;
  }
  r.measures = warp_measures(compare_warp(c, *got, *ref, kFrame));
  if (options.keep) {
    CaseFile f = warp_ground_case_file(c, config, seed);
    f.put("expected.rgba", ref->rgba);
    f.put("expected.last_seen", ref->last_seen);
    f.put("actual.rgba", got->rgba);
    f.put("actual.last_seen", got->last_seen);
    r.file = std::move(f);
  }
  return r;
}

}  // namespace

CaseFile warp_ground_case_file(const WarpCase& c,
                               const std::optional<kernels::WarpGroundConfig>& config,
                               std::uint64_t seed) {
  CaseFile f;
  f.kernel = "warp_ground";
  f.seed = seed;
  put_camera(f, "camera", c.camera);
  put_pose(f, "T_world_cam", c.T_world_cam);
  put_grid(f, "grid", c.grid);
  f.numbers["config"] =
      config ? std::vector<double>{double(config->workgroup_x), double(config->workgroup_y),
                                   double(static_cast<std::uint32_t>(config->image_layout.value_or(
                                       kernels::WarpImageLayout::kRgb8)))}
             : std::vector<double>{};
  f.put("input.image", c.image.pixels);
  return f;
}

bool near_warp_boundary(const CameraModel& cam, const reference::FloorProjection& p, double fold) {
  if (std::abs(p.z_cam) < 1e-6) return true;
  if (std::isfinite(fold) && std::abs(p.r2 - fold) < 1e-4 * fold) return true;
  const double margin = std::min({std::abs(p.u), std::abs(p.v), std::abs(p.u - (cam.width - 1.0)),
                                  std::abs(p.v - (cam.height - 1.0))});
  return margin < kWarpBoundaryBandPx;
}

WarpComparison compare_warp(const WarpCase& c, const FloorMosaic& kernel, const FloorMosaic& ref,
                            std::uint32_t frame, bool check_untouched) {
  WarpComparison r;
  const double fold = fold_radius_sq(c.camera.distortion);
  r.cells = c.grid.cell_count();
  for (std::uint32_t j = 0; j < c.grid.height; ++j) {
    for (std::uint32_t i = 0; i < c.grid.width; ++i) {
      const std::size_t cell = c.grid.index(i, j);
      const bool kw = kernel.last_seen[cell] == frame;
      const bool rw = ref.last_seen[cell] == frame;
      r.ref_written += rw;
      if (check_untouched && !kw && !rw &&
          (kernel.rgba[cell] != ref.rgba[cell] || kernel.last_seen[cell] != ref.last_seen[cell])) {
        ++r.untouched_violations;
      }
      if (kw != rw) {
        const auto p = reference::project_floor_point(
            c.camera, c.T_world_cam, c.grid.cell_centre_x(i), c.grid.cell_centre_y(j), fold);
        (near_warp_boundary(c.camera, p, fold) ? r.mask_excused : r.mask_mismatch)++;
        continue;
      }
      if (!kw) continue;
      ++r.both_written;
      int d = 0;
      for (int ch = 0; ch < 4; ++ch) {
        d = std::max(d,
                     std::abs(channel_of(kernel.rgba[cell], ch) - channel_of(ref.rgba[cell], ch)));
      }
      if (d > 1) ++r.diff_over_1;
      if (d > r.max_diff) {
        r.max_diff = d;
        r.worst_cell = cell;
        r.worst_kernel = kernel.rgba[cell];
        r.worst_reference = ref.rgba[cell];
      }
    }
  }
  return r;
}

std::vector<Measure> warp_measures(const WarpComparison& r) {
  const double per_mille =
      r.both_written ? 1000.0 * static_cast<double>(r.diff_over_1) / r.both_written : 0.0;
  return {
      {"cells written by one side only, away from a boundary", double(r.mask_mismatch), 0},
      {"cells changed without being written", double(r.untouched_violations), 0},
      {"colour |kernel - reference| per channel", double(r.max_diff), kWarpMaxChannelDiff},
      {"cells with |d| > 1, per mille of those written", per_mille, kWarpOver1PerMille},
  };
}

std::optional<WarpCase> draw_warp_case(Prng& rng, std::uint32_t w, std::uint32_t h) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    WarpCase c = random_warp_case(rng, w, h, rng.uniform(0.2, 1.2));
    FloorMosaic m = FloorMosaic::blank(c.grid);
    if (!reference::warp_ground(c.image, c.camera, c.T_world_cam, 0, m).ok()) continue;
    if (m.seen_cells() * 10 >= c.grid.cell_count() * 3) return c;
  }
  return std::nullopt;
}

Result<FloorMosaic> run_warp_kernel(vk::Context& ctx, const WarpCase& c, std::uint32_t frame,
                                    std::optional<kernels::WarpGroundConfig> config,
                                    vk::FrameStats* stats) {
  auto mosaic = kernels::DeviceFloorMosaic::create(ctx, c.grid);
  if (!mosaic) return mosaic.error();
  auto kernel = kernels::WarpGroundKernel::create(ctx, c.camera, *mosaic, config);
  if (!kernel) return kernel.error();
  auto rec = vk::FrameRecorder::create(ctx);
  if (!rec) return rec.error();
  auto done = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
    STEPMAP_TRY(f.fill(mosaic->rgba(), kWarpPoisonRgba));
    STEPMAP_TRY(f.fill(mosaic->last_seen(), kWarpPoisonStamp));
    STEPMAP_TRY(kernel->record(f, c.image, c.T_world_cam, frame));
    return mosaic->record_download(f);
  });
  if (!done) return done.error();
  if (stats) *stats = *done;
  return mosaic->read();
}

Result<FloorMosaic> run_warp_reference(const WarpCase& c, std::uint32_t frame) {
  FloorMosaic m = FloorMosaic::blank(c.grid);
  m.rgba.assign(m.rgba.size(), kWarpPoisonRgba);
  m.last_seen.assign(m.last_seen.size(), kWarpPoisonStamp);
  const Status s = reference::warp_ground(c.image, c.camera, c.T_world_cam, frame, m);
  if (!s.ok()) return s.error();
  return m;
}

CaseResult warp_ground_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options) {
  Prng rng(seed);
  const auto [w, h] =
      kWarpCaseSizes[rng.below(static_cast<std::uint32_t>(std::size(kWarpCaseSizes)))];
  const auto& config =
      kWarpCaseConfigs[rng.below(static_cast<std::uint32_t>(std::size(kWarpCaseConfigs)))];
  auto c = draw_warp_case(rng, w, h);
  if (!c) {
    return refused_case("warp_ground", seed, "no random case reached 30 % coverage");
  }
  return judge(ctx, *c, config, seed, options);
}

CaseResult warp_ground_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options) {
  CaseResult bad;
  bad.kernel = "warp_ground";
  bad.seed = file.seed;
  WarpCase c;
  auto camera = get_camera(file, "camera");
  auto pose = get_pose(file, "T_world_cam");
  auto grid = get_grid(file, "grid");
  auto image = file.get<std::uint8_t>("input.image");
  auto config_numbers = file.number_list("config");
  for (const std::string* e :
       {camera ? nullptr : &camera.message(), pose ? nullptr : &pose.message(),
        grid ? nullptr : &grid.message(), image ? nullptr : &image.message(),
        config_numbers ? nullptr : &config_numbers.message()}) {
    if (e) {
      bad.error = *e;
      return bad;
    }
  }
  c.camera = *camera;
  c.T_world_cam = *pose;
  c.grid = *grid;
  if (image->size() != std::size_t{c.camera.width} * c.camera.height * 3) {
    bad.error = "input.image does not hold width x height RGB pixels";
    return bad;
  }
  c.image = ImageRGB8(c.camera.width, c.camera.height);
  c.image.pixels = std::move(*image);
  std::optional<kernels::WarpGroundConfig> config;
  if (!config_numbers->empty()) {
    const auto& n = *config_numbers;
    const auto wx = integer_in_range<std::uint32_t>(n.size() == 3 ? n[0] : -1);
    const auto wy = integer_in_range<std::uint32_t>(n.size() == 3 ? n[1] : -1);
    if (!wx || !wy || *wx == 0 || *wy == 0 || *wx > 1024 || *wy > 1024 ||
        (n[2] != 0 && n[2] != 1)) {
      bad.error = "parameter 'config': not a workgroup size and an image layout";
      return bad;
    }
    config = kernels::WarpGroundConfig{*wx, *wy, static_cast<kernels::WarpImageLayout>(n[2])};
  }
  return judge(ctx, c, config, file.seed, options);
}

}  // namespace stepmap::conformance
