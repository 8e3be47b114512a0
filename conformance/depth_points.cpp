#include "stepmap/conformance/depth_points.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>

#include "stepmap/conformance/case_codec.h"
#include "stepmap/kernels/depth_points.h"
#include "stepmap/reference/scatter_max_heights.h"
#include "stepmap/runtime/context.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/submit_frame.h"

namespace stepmap::conformance {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A head-height sensor looking down and ahead, somewhere on a 4 m floor.
Pose random_sensor_pose(Prng& rng) {
  const double yaw = rng.uniform(-3.14, 3.14), pitch = rng.uniform(0.5, 1.4);
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-std::numbers::pi / 2 - pitch, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0.4, 1.6));
  return T;
}

// Boxes around points the frame holds, so the filter drops some: centred on the world points of
// random valid pixels, 0.05 .. 0.6 m a side, at any orientation.
std::vector<BodyBox> boxes_around_points(Prng& rng, const DepthCase& c) {
  std::vector<reference::Point4> points;
  reference::depth_points(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far, points);
  std::vector<BodyBox> body;
  const std::uint32_t boxes = 1 + rng.below(12);
  for (std::uint32_t b = 0; b < boxes * 20 && body.size() < boxes; ++b) {
    const auto& q = points[rng.below(static_cast<std::uint32_t>(points.size()))];
    if (q[3] == 0) continue;
    BodyBox box;
    box.T_world_box.linear() =
        Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal())
            .normalized()
            .toRotationMatrix();
    box.T_world_box.translation() = Eigen::Vector3d(q[0], q[1], q[2]);
    box.size =
        Eigen::Vector3d(rng.uniform(0.05, 0.6), rng.uniform(0.05, 0.6), rng.uniform(0.05, 0.6));
    body.push_back(box);
  }
  return body;
}

struct PointComparison {
  std::size_t pixels = 0, valid = 0, excused = 0, validity_mismatch = 0, nonzero_invalid = 0;
  double worst_ratio = 0;  // max |kernel - reference| / tolerance over coordinates
};

PointComparison compare_points(const DepthCase& c, const std::vector<reference::Point4>& got) {
  PointComparison r;
  std::vector<reference::Point4> ref;
  reference::depth_points(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far, ref, c.filters,
                          c.camera.width, c.body);
  std::vector<double> normal_z;
  if (c.filters.steep_cos > 0) {
    normal_z = reference::surface_normal_z(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far,
                                           c.camera.width);
  }
  std::vector<reference::Point4> unfiltered;
  if (!c.body.empty()) {
    reference::depth_points(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far, unfiltered,
                            c.filters, c.camera.width);
  }
  const auto borderline = [&](std::size_t i) {
    if (!normal_z.empty() && std::abs(normal_z[i] - c.filters.steep_cos) < kDepthSteepBand)
      return true;
    if (unfiltered.empty() || unfiltered[i][3] == 0) return false;
    const Eigen::Vector3d q(unfiltered[i][0], unfiltered[i][1], unfiltered[i][2]);
    return std::abs(reference::depth_inside_body(q, c.body, c.filters.body_margin)) <
           kDepthBodyBand;
  };
  const double t1 = c.T_world_cam.translation().cwiseAbs().sum();
  r.pixels = ref.size();
  for (std::size_t i = 0; i < ref.size() && i < got.size(); ++i) {
    if (got[i][3] != ref[i][3]) {
      (borderline(i) ? r.excused : r.validity_mismatch)++;
      continue;
    }
    if (ref[i][3] == 0.0f) {
      r.nonzero_invalid +=
          (std::bit_cast<std::uint32_t>(got[i][0]) | std::bit_cast<std::uint32_t>(got[i][1]) |
           std::bit_cast<std::uint32_t>(got[i][2])) != 0;
      continue;
    }
    ++r.valid;
    const double ray =
        std::max({std::abs(c.rays[i][0]), std::abs(c.rays[i][1]), std::abs(c.rays[i][2])});
    const double tolerance = kDepthPointTolerance * (1.0 + t1 + 3.0 * std::abs(c.depth[i]) * ray);
    for (std::size_t a = 0; a < 3; ++a) {
      r.worst_ratio =
          std::max(r.worst_ratio, std::abs(static_cast<double>(got[i][a]) - ref[i][a]) / tolerance);
    }
  }
  if (got.size() != ref.size()) r.validity_mismatch += std::max(got.size(), ref.size());
  return r;
}

std::size_t differing_words(const DepthOutput& a, const DepthOutput& b) {
  std::size_t n = 0;
  const std::size_t points = std::min(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < points; ++i)
    n += std::memcmp(a.points[i].data(), b.points[i].data(), sizeof(reference::Point4)) != 0;
  for (std::size_t i = 0; i < std::min(a.heights.size(), b.heights.size()); ++i)
    n += (a.heights[i] != b.heights[i]) + (a.counts[i] != b.counts[i]);
  n += std::max(a.points.size(), b.points.size()) - points;
  n += a.heights.size() != b.heights.size() || a.counts.size() != b.counts.size();
  return n;
}

}  // namespace

CaseFile depth_case_file(const std::string& kernel, const DepthCase& c,
                         kernels::ScatterRequest request, std::uint64_t seed) {
  CaseFile f;
  f.kernel = kernel;
  f.seed = seed;
  f.numbers["native_float"] = {request == kernels::ScatterRequest::Native ? 1.0 : 0.0};
  put_camera(f, "camera", c.camera);
  put_pose(f, "T_world_cam", c.T_world_cam);
  put_grid(f, "grid", c.grid);
  put_boxes(f, "body", c.body);
  f.numbers["kind"] = {c.kind == DepthKind::kZ ? 1.0 : 0.0};
  f.numbers["interval"] = {c.near, c.far};
  f.numbers["filters"] = {c.filters.flying_jump, c.filters.steep_cos, c.filters.body_margin};
  f.put("input.depth", c.depth);
  f.put("input.offsets", c.offsets);
  return f;
}

namespace {

Result<DepthCase> get_depth_case(const CaseFile& f) {
  DepthCase c;
  auto camera = get_camera(f, "camera");
  if (!camera) return camera.error();
  auto pose = get_pose(f, "T_world_cam");
  if (!pose) return pose.error();
  auto grid = get_grid(f, "grid");
  if (!grid) return grid.error();
  auto body = get_boxes(f, "body");
  if (!body) return body.error();
  auto kind = f.number("kind");
  auto interval = f.number_list("interval", 2);
  auto filters = f.number_list("filters", 3);
  if (!kind || !interval || !filters)
    return make_error("the case lacks 'kind', 'interval' or 'filters'");
  auto depth = f.get<float>("input.depth");
  if (!depth) return depth.error();
  auto offsets = f.get<float>("input.offsets");
  if (!offsets) return offsets.error();
  c.camera = *camera;
  c.T_world_cam = *pose;
  c.grid = *grid;
  c.body = *body;
  c.kind = *kind != 0 ? DepthKind::kZ : DepthKind::kRadial;
  c.near = static_cast<float>((*interval)[0]);
  c.far = static_cast<float>((*interval)[1]);
  c.filters.flying_jump = static_cast<float>((*filters)[0]);
  c.filters.steep_cos = static_cast<float>((*filters)[1]);
  c.filters.body_margin = static_cast<float>((*filters)[2]);
  c.depth = std::move(*depth);
  c.offsets = std::move(*offsets);
  const std::size_t pixels = std::size_t{c.camera.width} * c.camera.height;
  if (c.depth.size() != pixels || (!c.offsets.empty() && c.offsets.size() != pixels))
    return make_error("input.depth and input.offsets must hold width x height values");
  c.rays = depth_ray_table(c.camera, c.kind);
  return c;
}

// The shared body of both entries: the case through the kernels, judged by `which`.
CaseResult judge(vk::Context& ctx, const std::string& which, const DepthCase& c,
                 kernels::ScatterRequest request, std::uint64_t seed, const RunOptions& options) {
  CaseResult r;
  r.kernel = which;
  r.seed = seed;
  r.description = std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) +
                  (c.surface ? " surface" : " random ranges") + ", " +
                  std::to_string(c.body.size()) + " body boxes, grid " +
                  std::to_string(c.grid.width) + "x" + std::to_string(c.grid.height);
  auto unfused = run_depth_kernels(ctx, c, request, false);
  if (!unfused) {
    r.error = unfused.message();
    return r;
  }
  r.features.push_back(std::string("scatter path ") +
                       std::string(kernels::to_string(unfused->path)));
  std::optional<DepthOutput> fused;
  if (which == "depth_points") {
    auto f = run_depth_kernels(ctx, c, request, true);
    if (!f) {
      r.error = f.message();
      return r;
    }
    fused = std::move(*f);
    r.measures = depth_points_measures(c, *unfused, *fused);
  } else {
    r.measures = scatter_max_measures(c, *unfused);
  }
  if (options.keep) {
    CaseFile f = depth_case_file(which, c, request, seed);
    f.put("actual.points", unfused->points);
    f.put("actual.heights", unfused->heights);
    f.put("actual.counts", unfused->counts);
    std::vector<reference::Point4> ref;
    reference::depth_points(c.depth, c.rays, c.offsets, c.T_world_cam, c.near, c.far, ref,
                            c.filters, c.camera.width, c.body);
    f.put("expected.points", ref);
    std::vector<std::uint32_t> heights, counts;
    reference::scatter_max_heights(unfused->points, c.grid, heights, counts);
    f.put("expected.heights", heights);
    f.put("expected.counts", counts);
    r.file = std::move(f);
  }
  return r;
}

CaseResult generated(vk::Context& ctx, const std::string& which, std::uint64_t seed,
                     const RunOptions& options) {
  Prng rng(seed);
  const auto [w, h] =
      kDepthCaseSizes[rng.below(static_cast<std::uint32_t>(std::size(kDepthCaseSizes)))];
  const kernels::ScatterRequest request = draw_scatter_request(ctx, rng, options);
  return judge(ctx, which, random_depth_case(rng, w, h), request, seed, options);
}

CaseResult replay(vk::Context& ctx, const std::string& which, const CaseFile& file,
                  const RunOptions& options) {
  auto c = get_depth_case(file);
  auto native = file.number("native_float");
  if (!c || !native) {
    return refused_case(which, file.seed, c ? native.message() : c.message());
  }
  const auto request = *native != 0 && !options.portable_only ? kernels::ScatterRequest::Native
                                                              : kernels::ScatterRequest::Portable;
  return judge(ctx, which, *c, request, file.seed, options);
}

}  // namespace

kernels::ScatterRequest draw_scatter_request(const vk::Context& ctx, Prng& rng,
                                             const RunOptions& options) {
  const bool native =
      kernels::choose_scatter_path(ctx.snapshot(), kernels::ScatterRequest::Native).ok();
  // The coin is drawn whenever the device has both paths, so a seed is the same case either way.
  const bool coin = native && rng.uniform() < 0.5;
  return coin && !options.portable_only ? kernels::ScatterRequest::Native
                                        : kernels::ScatterRequest::Portable;
}

DepthCase random_depth_case(Prng& rng, std::uint32_t w, std::uint32_t h) {
  DepthCase c;
  c.camera.width = w;
  c.camera.height = h;
  c.camera.fx = rng.uniform(0.6, 1.2) * w;
  c.camera.fy = c.camera.fx * rng.uniform(0.9, 1.1);
  c.camera.cx = (w - 1) / 2.0 + rng.uniform(-3, 3);
  c.camera.cy = (h - 1) / 2.0 + rng.uniform(-3, 3);
  c.camera.distortion.k1 = rng.uniform(-0.3, 0.1);
  c.camera.distortion.k2 = rng.uniform(-0.05, 0.1);
  c.kind = rng.uniform() < 0.5 ? DepthKind::kRadial : DepthKind::kZ;
  c.rays = depth_ray_table(c.camera, c.kind);
  c.near = static_cast<float>(rng.uniform(0.1, 0.5));
  c.far = static_cast<float>(rng.uniform(3, 8));
  c.filters.flying_jump = rng.uniform() < 0.5 ? 0.0f : static_cast<float>(rng.uniform(0.01, 0.2));
  c.filters.steep_cos = rng.uniform() < 0.5 ? 0.0f : static_cast<float>(rng.uniform(0.2, 0.7));
  // Half the frames are independent random ranges (every slope, every jump); half are a surface
  // seen by a sensor (a slanted floor with a raised step and a little noise), where the filters
  // make real decisions on whole regions.
  c.surface = rng.uniform() < 0.5;
  const double base = rng.uniform(0.8, 2.0), slope = rng.uniform(0.5, 3.0);
  for (std::uint32_t i = 0; i < w * h; ++i) {
    const double u = rng.uniform();
    const std::uint32_t x = i % w, y = i / w;
    // Mostly valid ranges, plus every kind of bad pixel a sensor produces.
    float d = static_cast<float>(rng.uniform(0.2, 9.0));
    if (c.surface) {
      d = static_cast<float>(base + slope * (h - y) / h - (x > w / 2 ? 0.3 : 0.0) +
                             rng.normal() * 0.002);
    }
    if (u < 0.04)
      d = kNaN;
    else if (u < 0.06)
      d = 0.0f;
    else if (u < 0.08)
      d = -1.0f;
    else if (u < 0.09)
      d = std::numeric_limits<float>::infinity();
    else if (u < 0.10)
      d = 1e30f;
    c.depth.push_back(d);
  }
  if (rng.uniform() < 0.5) {
    for (std::uint32_t i = 0; i < w * h; ++i)
      c.offsets.push_back(static_cast<float>(rng.uniform(-0.02, 0.02)));
  }
  c.T_world_cam = random_sensor_pose(rng);
  c.grid = *grid_from_extent(-6, -6, 12, 12, rng.uniform() < 0.5 ? 0.02 : 0.05);
  if (rng.uniform() < 0.34) {
    c.body = boxes_around_points(rng, c);
    c.filters.body_margin = static_cast<float>(rng.uniform(0, 0.05));
  }
  return c;
}

Result<DepthOutput> run_depth_kernels(vk::Context& ctx, const DepthCase& c,
                                      kernels::ScatterRequest request, bool fused,
                                      const DepthKernels* reuse) {
  std::optional<kernels::DepthPointsKernel> made_points;
  std::optional<kernels::ScatterMaxKernel> made_scatter;
  kernels::DepthPointsKernel* points = reuse ? reuse->points : nullptr;
  kernels::ScatterMaxKernel* scatter = reuse ? reuse->scatter : nullptr;
  if (!points) {
    auto k = kernels::DepthPointsKernel::create(ctx, c.rays, c.camera.width);
    if (!k) return k.error();
    points = &made_points.emplace(std::move(*k));
  }
  if (!scatter) {
    auto k =
        kernels::ScatterMaxKernel::create(ctx, c.grid, points->points(), points->pixels(), request);
    if (!k) return k.error();
    scatter = &made_scatter.emplace(std::move(*k));
  }
  auto rec = vk::FrameRecorder::create(ctx);
  if (!rec) return rec.error();
  auto stats = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
    // Poison, so that a word the kernel leaves unwritten shows.
    STEPMAP_TRY(f.fill(points->points(), 0xDEADBEEFu));
    STEPMAP_TRY(f.fill(scatter->heights_buffer(), 0xDEADBEEFu));
    STEPMAP_TRY(f.fill(scatter->counts_buffer(), 0xDEADBEEFu));
    STEPMAP_TRY(points->record(f, c.depth, c.offsets, c.T_world_cam, c.near, c.far, c.filters,
                               c.body, fused ? scatter : nullptr));
    if (!fused) STEPMAP_TRY(scatter->record(f, points->pixels()));
    STEPMAP_TRY(f.download(points->points()));
    return scatter->record_download(f);
  });
  if (!stats) return stats.error();
  DepthOutput out;
  const auto bytes = points->points().host_bytes();
  out.points.resize(points->pixels());
  std::memcpy(out.points.data(), bytes.data(), out.points.size() * sizeof(reference::Point4));
  out.heights = scatter->heights();
  out.counts.assign(scatter->counts().begin(), scatter->counts().end());
  out.path = scatter->path();
  return out;
}

std::vector<Measure> depth_points_measures(const DepthCase& c, const DepthOutput& unfused,
                                           const DepthOutput& fused) {
  const PointComparison p = compare_points(c, unfused.points);
  return {
      {"pixels whose validity differs, away from a filter's threshold", double(p.validity_mismatch),
       0},
      {"invalid pixels not all zero", double(p.nonzero_invalid), 0},
      {"worst coordinate error / tolerance", p.worst_ratio, 1.0},
      {"pixels excused at a filter's threshold", double(p.excused), double(p.pixels / 200 + 1)},
      {"words where the fused scatter differs from the separate one",
       double(differing_words(unfused, fused)), 0},
  };
}

std::vector<Measure> scatter_max_measures(const DepthCase& c, const DepthOutput& out) {
  std::vector<std::uint32_t> heights, counts;
  reference::scatter_max_heights(out.points, c.grid, heights, counts);
  std::size_t height_mismatch = 0, count_mismatch = 0;
  for (std::size_t cell = 0; cell < heights.size(); ++cell) {
    height_mismatch += cell >= out.heights.size() || out.heights[cell] != heights[cell];
    count_mismatch += cell >= out.counts.size() || out.counts[cell] != counts[cell];
  }
  return {{"cells whose height differs (bit-exact)", double(height_mismatch), 0},
          {"cells whose count differs", double(count_mismatch), 0}};
}

CaseResult depth_points_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& options) {
  return generated(ctx, "depth_points", seed, options);
}
CaseResult depth_points_replay(vk::Context& ctx, const CaseFile& file, const RunOptions& options) {
  return replay(ctx, "depth_points", file, options);
}
CaseResult scatter_max_heights_generated(vk::Context& ctx, std::uint64_t seed,
                                         const RunOptions& options) {
  return generated(ctx, "scatter_max_heights", seed, options);
}
CaseResult scatter_max_heights_replay(vk::Context& ctx, const CaseFile& file,
                                      const RunOptions& options) {
  return replay(ctx, "scatter_max_heights", file, options);
}

}  // namespace stepmap::conformance
