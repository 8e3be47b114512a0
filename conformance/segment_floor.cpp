#include "stepmap/conformance/segment_floor.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "stepmap/conformance/case_codec.h"
#include "stepmap/core/file_checks.h"
#include "stepmap/core/image.h"
#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/kernels/mask_layer.h"
#include "stepmap/kernels/morph_mask.h"
#include "stepmap/kernels/occupancy_from_mask.h"
#include "stepmap/kernels/segment_floor.h"
#include "stepmap/reference/morph_mask.h"
#include "stepmap/reference/occupancy_from_mask.h"
#include "stepmap/reference/segment_floor.h"
#include "stepmap/runtime/context.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/submit_frame.h"

namespace stepmap::conformance {

namespace {

// Colour classes: boxes around a few random colours, learnt from samples as `segment learn` does;
// now and then a class whose box holds the first one's (a colour of both is the first's: the
// kernel's class table must keep the order).
std::vector<ColourClass> random_classes(Prng& rng,
                                        std::vector<std::array<std::uint8_t, 3>>& centres) {
  std::vector<ColourClass> classes;
  const std::uint32_t n = 1 + rng.below(static_cast<std::uint32_t>(kMaxColourClasses));
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::array<std::uint8_t, 3> c{rng.byte(), rng.byte(), rng.byte()};
    centres.push_back(c);
    std::vector<std::array<std::uint8_t, 3>> samples;
    for (int s = 0; s < 200; ++s) {
      std::array<std::uint8_t, 3> p{};
      for (std::size_t ch = 0; ch < 3; ++ch)
        p[ch] = static_cast<std::uint8_t>(std::clamp(c[ch] + int(rng.below(21)) - 10, 0, 255));
      samples.push_back(p);
    }
    classes.push_back(*learn_colour_class("c" + std::to_string(k), samples));
  }
  if (classes.size() < kMaxColourClasses && rng.uniform() < 0.5) {
    ColourClass wide = classes.front();
    wide.name = "wide";
    for (std::size_t ch = 0; ch < 3; ++ch) {
      wide.lo[ch] = static_cast<std::uint8_t>(std::max(0, wide.lo[ch] - 6));
      wide.hi[ch] = static_cast<std::uint8_t>(std::min(255, wide.hi[ch] + 6));
    }
    classes.insert(classes.begin() + 1, wide);
  }
  return classes;
}

// Robot boxes standing on the grid, some tilted.
std::vector<BodyBox> random_body(Prng& rng, const GridSpec& grid) {
  std::vector<BodyBox> body;
  for (std::uint32_t b = 0, n = rng.below(8); b < n; ++b) {
    BodyBox box;
    box.T_world_box.linear() =
        (Eigen::AngleAxisd(rng.uniform(-3.14, 3.14), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(rng.uniform(-0.3, 0.3), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    box.T_world_box.translation() =
        Eigen::Vector3d(grid.x0 + rng.uniform(0, grid.width_m()),
                        grid.y0 + rng.uniform(0, grid.height_m()), rng.uniform(0.02, 0.6));
    box.size = Eigen::Vector3d(rng.uniform(0.05, 0.4), rng.uniform(0.05, 0.3), 0.1);
    body.push_back(box);
  }
  return body;
}

// The class layer as the warp leaves it (each written colour's class: the warp's own conformance
// checks it), from the reference without the robot; bytes past the width hold junk (0xA5) that
// the segmentation must ignore.
std::vector<std::uint32_t> class_layer(const CameraCase& c) {
  const std::uint32_t pitch = kernels::mosaic_row_pitch(c.grid.width);
  const auto values =
      reference::segment_floor(c.rgba, c.seen, pitch, c.grid, c.classes, {}, c.body_margin);
  const std::size_t row_bytes = std::size_t{kernels::class_layer_row_words(c.grid.width)} * 4;
  std::vector<std::uint8_t> bytes(row_bytes * c.grid.height, 0xA5);
  for (std::uint32_t j = 0; j < c.grid.height; ++j)
    for (std::uint32_t i = 0; i < c.grid.width; ++i)
      bytes[j * row_bytes + i] = static_cast<std::uint8_t>(values[c.grid.index(i, j)]);
  std::vector<std::uint32_t> words(bytes.size() / 4);
  std::memcpy(words.data(), bytes.data(), bytes.size());
  return words;
}

void put_camera_case(CaseFile& f, const CameraCase& c) {
  put_grid(f, "grid", c.grid);
  put_grid(f, "occupancy_grid", c.occupancy);
  put_boxes(f, "body", c.body);
  std::vector<double> classes;
  for (const ColourClass& k : c.classes)
    for (std::size_t ch = 0; ch < 3; ++ch)
      classes.insert(classes.end(), {double(k.lo[ch]), double(k.hi[ch])});
  f.numbers["classes"] = classes;
  f.numbers["opening"] = {double(c.open_x), double(c.open_y)};
  f.numbers["body_margin"] = {c.body_margin};
  f.put("input.rgba", c.rgba);
  f.put("input.last_seen", c.seen);
}

Result<CameraCase> get_camera_case(const CaseFile& f) {
  CameraCase c;
  auto grid = get_grid(f, "grid");
  if (!grid) return grid.error();
  auto occ = get_grid(f, "occupancy_grid");
  if (!occ) return occ.error();
  auto body = get_boxes(f, "body");
  if (!body) return body.error();
  auto classes = f.number_list("classes");
  auto opening = f.number_list("opening", 2);
  auto margin = f.number("body_margin");
  if (!classes || !opening || !margin)
    return make_error("the case lacks 'classes', 'opening' or 'body_margin'");
  c.grid = *grid;
  c.occupancy = *occ;
  c.body = *body;
  if (classes->empty() || classes->size() % 6 != 0 || classes->size() / 6 > kMaxColourClasses)
    return make_error("parameter 'classes': 1 to 8 classes of 6 bounds");
  for (std::size_t k = 0; k < classes->size() / 6; ++k) {
    ColourClass cls;
    cls.name = "c" + std::to_string(k);
    for (std::size_t ch = 0; ch < 3; ++ch) {
      const auto lo = integer_in_range<std::uint8_t>((*classes)[k * 6 + ch * 2]);
      const auto hi = integer_in_range<std::uint8_t>((*classes)[k * 6 + ch * 2 + 1]);
      if (!lo || !hi) return make_error("parameter 'classes': bounds are bytes");
      cls.lo[ch] = *lo;
      cls.hi[ch] = *hi;
    }
    c.classes.push_back(cls);
  }
  const auto ox = integer_in_range<std::uint32_t>((*opening)[0]);
  const auto oy = integer_in_range<std::uint32_t>((*opening)[1]);
  if (!ox || !oy || *ox < 1 || *oy < 1 || *ox > 63 || *oy > 63)
    return make_error("parameter 'opening': two sizes in 1 .. 63");
  c.open_x = *ox;
  c.open_y = *oy;
  c.body_margin = static_cast<float>(*margin);
  auto rgba = f.get<std::uint32_t>("input.rgba");
  if (!rgba) return rgba.error();
  auto seen = f.get<std::uint32_t>("input.last_seen");
  if (!seen) return seen.error();
  const std::size_t words = std::size_t{kernels::mosaic_row_pitch(c.grid.width)} * c.grid.height;
  if (rgba->size() != words || seen->size() != words)
    return make_error("input.rgba and input.last_seen must hold row pitch x height words");
  c.rgba = std::move(*rgba);
  c.seen = std::move(*seen);
  return c;
}

using MeasureFn = std::vector<Measure> (*)(const CameraCase&, const CameraOutput&);

CaseResult judge(vk::Context& ctx, const std::string& which, MeasureFn measure, const CameraCase& c,
                 std::uint64_t seed, const RunOptions& options) {
  CaseResult r;
  r.kernel = which;
  r.seed = seed;
  r.description = "grid " + std::to_string(c.grid.width) + "x" + std::to_string(c.grid.height) +
                  ", " + std::to_string(c.classes.size()) + " classes, " +
                  std::to_string(c.body.size()) + " boxes, opening " + std::to_string(c.open_x) +
                  "x" + std::to_string(c.open_y) + ", occupancy " +
                  std::to_string(c.occupancy.width) + "x" + std::to_string(c.occupancy.height);
  auto out = run_camera_kernels(ctx, c);
  if (!out) {
    r.error = out.message();
    return r;
  }
  r.measures = measure(c, *out);
  if (options.keep) {
    CaseFile f;
    f.kernel = which;
    f.seed = seed;
    put_camera_case(f, c);
    const std::uint32_t pitch = kernels::mosaic_row_pitch(c.grid.width);
    f.put("expected.segment", reference::segment_floor(c.rgba, c.seen, pitch, c.grid, c.classes,
                                                       c.body, c.body_margin));
    f.put("expected.mask",
          reference::open_obstacles(out->segment, c.grid.width, c.grid.height, c.open_x, c.open_y));
    f.put("expected.occupancy",
          reference::occupancy_from_mask(out->mask, out->segment, c.grid, c.occupancy));
    f.put("actual.segment", out->segment);
    f.put("actual.mask", out->mask);
    f.put("actual.occupancy", out->occupancy);
    r.file = std::move(f);
  }
  return r;
}

CaseResult generated(vk::Context& ctx, const std::string& which, MeasureFn measure,
                     std::uint64_t seed, const RunOptions& options) {
  Prng rng(seed);
  const bool on_mosaic = rng.uniform() < 0.33;
  return judge(ctx, which, measure, random_camera_case(rng, on_mosaic), seed, options);
}

CaseResult replay(vk::Context& ctx, const std::string& which, MeasureFn measure,
                  const CaseFile& file, const RunOptions& options) {
  auto c = get_camera_case(file);
  if (!c) {
    return refused_case(which, file.seed, c.message());
  }
  return judge(ctx, which, measure, *c, file.seed, options);
}

}  // namespace

CameraCase random_camera_case(Prng& rng, bool occupancy_on_mosaic_grid) {
  CameraCase c;
  const double res = rng.uniform() < 0.5 ? 0.01 : 0.02;
  c.grid = GridSpec{rng.uniform(-3, 0), rng.uniform(-3, 0), res, 37 + rng.below(300),
                    29 + rng.below(250)};
  std::vector<std::array<std::uint8_t, 3>> centres;
  c.classes = random_classes(rng, centres);
  const std::uint32_t pitch = kernels::mosaic_row_pitch(c.grid.width);
  c.rgba.assign(std::size_t{pitch} * c.grid.height, 0xDEADBEEFu);
  c.seen.assign(c.rgba.size(), 0xFFFFFFFFu);
  for (std::uint32_t j = 0; j < c.grid.height; ++j) {
    for (std::uint32_t i = 0; i < c.grid.width; ++i) {
      const std::size_t m = std::size_t{j} * pitch + i;
      if (rng.uniform() < 0.1) continue;  // never seen
      c.seen[m] = rng.below(50);
      const bool blob = ((i / 9) + (j / 7)) % 3 == 0 || rng.uniform() < 0.05;
      if (blob) {
        const auto& k = centres[(i / 9 + j / 7) % centres.size()];
        c.rgba[m] = pack_rgba(k[0], k[1], k[2]);
      } else {
        c.rgba[m] = pack_rgba(rng.byte(), rng.byte(), rng.byte());
      }
    }
  }
  c.body = random_body(rng, c.grid);
  // Small elements, and now and then large ones (up to 63: shifts across whole words).
  c.open_x = rng.uniform() < 0.3 ? 20 + rng.below(44) : 1 + rng.below(6);
  c.open_y = rng.uniform() < 0.3 ? 20 + rng.below(44) : 1 + rng.below(6);
  c.body_margin = static_cast<float>(rng.uniform(0, 0.05));
  // Occupancy at a coarser, a finer and an offset non-integer resolution.
  const double coarse = res * (rng.uniform() < 0.3 ? 0.7 : (rng.uniform() < 0.5 ? 5.0 : 2.37));
  c.occupancy = GridSpec{c.grid.x0 + rng.uniform(-0.3, 0.3), c.grid.y0 + rng.uniform(-0.3, 0.3),
                         coarse, static_cast<std::uint32_t>(c.grid.width_m() / coarse) + 3,
                         static_cast<std::uint32_t>(c.grid.height_m() / coarse) + 2};
  if (occupancy_on_mosaic_grid) c.occupancy = c.grid;
  return c;
}

Result<CameraOutput> run_camera_kernels(vk::Context& ctx, const CameraCase& c) {
  auto mosaic = kernels::DeviceFloorMosaic::create(ctx, c.grid, c.classes);
  if (!mosaic) return mosaic.error();
  auto segment = kernels::SegmentFloorKernel::create(ctx, *mosaic, c.body_margin);
  if (!segment) return segment.error();
  auto occupancy = kernels::OccupancyFromMaskKernel::create(ctx, c.grid, c.occupancy,
                                                            segment->mask(), segment->seen_bits());
  if (!occupancy) return occupancy.error();
  auto morph = kernels::MorphMaskKernel::create(ctx, c.grid, segment->mask(), segment->seen_bits(),
                                                occupancy->occupancy_buffer(), c.open_x, c.open_y);
  if (!morph) return morph.error();
  auto rec = vk::FrameRecorder::create(ctx);
  if (!rec) return rec.error();
  const auto classes = class_layer(c);
  auto done = vk::submit_frame(*rec, [&](vk::FrameRecorder& f) -> Status {
    STEPMAP_TRY(f.upload(mosaic->rgba(), std::as_bytes(std::span(c.rgba))));
    STEPMAP_TRY(f.upload(mosaic->last_seen(), std::as_bytes(std::span(c.seen))));
    STEPMAP_TRY(f.upload(mosaic->class_layer(), std::as_bytes(std::span(classes))));
    STEPMAP_TRY(segment->record(f, c.body));
    STEPMAP_TRY(morph->record(f, occupancy->written_by_dilation()));
    STEPMAP_TRY(occupancy->record(f));
    STEPMAP_TRY(segment->record_download_mask(f));
    STEPMAP_TRY(segment->record_download_segment(f));
    return occupancy->record_download(f);
  });
  if (!done) return done.error();
  CameraOutput out;
  out.segment = segment->segment();
  out.mask = kernels::unpack_mask(segment->mask_words(), c.grid);
  out.occupancy = occupancy->occupancy_values();
  return out;
}

std::vector<Measure> segment_floor_measures(const CameraCase& c, const CameraOutput& out) {
  const std::uint32_t pitch = kernels::mosaic_row_pitch(c.grid.width);
  const auto ref =
      reference::segment_floor(c.rgba, c.seen, pitch, c.grid, c.classes, c.body, c.body_margin);
  std::size_t excused = 0, mismatched = 0;
  for (std::uint32_t j = 0; j < c.grid.height; ++j) {
    for (std::uint32_t i = 0; i < c.grid.width; ++i) {
      const std::size_t cell = c.grid.index(i, j);
      if (cell < out.segment.size() && out.segment[cell] == ref[cell]) continue;
      const double d = reference::depth_under_body(c.grid.cell_centre_x(i), c.grid.cell_centre_y(j),
                                                   c.body, c.body_margin);
      (std::abs(d) < kSegmentBodyBand ? excused : mismatched)++;
    }
  }
  return {
      {"cells whose segment value differs, away from a robot box's edge", double(mismatched), 0},
      {"cells excused at a robot box's edge", double(excused), kSegmentMaxExcused}};
}

std::vector<Measure> morph_mask_measures(const CameraCase& c, const CameraOutput& out) {
  const auto ref =
      reference::open_obstacles(out.segment, c.grid.width, c.grid.height, c.open_x, c.open_y);
  std::size_t differ = 0;
  for (std::size_t cell = 0; cell < ref.size(); ++cell)
    differ += cell >= out.mask.size() || out.mask[cell] != ref[cell];
  return {{"cells whose opened mask differs (exact)", double(differ), 0}};
}

std::vector<Measure> occupancy_from_mask_measures(const CameraCase& c, const CameraOutput& out) {
  const auto ref = reference::occupancy_from_mask(out.mask, out.segment, c.grid, c.occupancy);
  std::size_t differ = 0;
  for (std::size_t cell = 0; cell < ref.size(); ++cell)
    differ += cell >= out.occupancy.size() || out.occupancy[cell] != ref[cell];
  return {{"occupancy cells that differ (exact)", double(differ), 0}};
}

CaseResult segment_floor_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& o) {
  return generated(ctx, "segment_floor", segment_floor_measures, seed, o);
}
CaseResult segment_floor_replay(vk::Context& ctx, const CaseFile& f, const RunOptions& o) {
  return replay(ctx, "segment_floor", segment_floor_measures, f, o);
}
CaseResult morph_mask_generated(vk::Context& ctx, std::uint64_t seed, const RunOptions& o) {
  return generated(ctx, "morph_mask", morph_mask_measures, seed, o);
}
CaseResult morph_mask_replay(vk::Context& ctx, const CaseFile& f, const RunOptions& o) {
  return replay(ctx, "morph_mask", morph_mask_measures, f, o);
}
CaseResult occupancy_from_mask_generated(vk::Context& ctx, std::uint64_t seed,
                                         const RunOptions& o) {
  return generated(ctx, "occupancy_from_mask", occupancy_from_mask_measures, seed, o);
}
CaseResult occupancy_from_mask_replay(vk::Context& ctx, const CaseFile& f, const RunOptions& o) {
  return replay(ctx, "occupancy_from_mask", occupancy_from_mask_measures, f, o);
}

}  // namespace stepmap::conformance
