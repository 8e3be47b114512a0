// The camera path after the warp, kernel against reference: shaders/segment_floor.comp,
// morph_mask.comp and occupancy_from_mask.comp against reference/segment_floor.cpp, morph_mask.cpp
// and occupancy_from_mask.cpp on random mosaics, colour classes, robot boxes, structuring elements
// and occupancy grids; the CPU labelling (core/blobs.h) against OpenCV; YUV against OpenCV on every
// colour.
//
// Tolerances: the segment layer, the opened mask and the occupancy grid are exact (integer
// arithmetic, and the occupancy cover computed once on the host), except segment cells whose
// centre lies within 1e-4 m of a robot box's edge: the kernel tests the footprint in float, the
// reference in double (float's 6e-8 relative error on coordinates of a few metres is 1e-6 m).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "prng.h"
#include "stepmap/core/blobs.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/kernels/device_floor_mosaic.h"
#include "stepmap/kernels/mask_layer.h"
#include "stepmap/kernels/morph_mask.h"
#include "stepmap/kernels/occupancy_from_mask.h"
#include "stepmap/kernels/segment_floor.h"
#include "stepmap/reference/morph_mask.h"
#include "stepmap/reference/occupancy_from_mask.h"
#include "stepmap/reference/segment_floor.h"
#include "vulkan_fixture.h"

namespace stepmap {
namespace {

TEST(ColourClasses, YuvMatchesOpenCvOnEveryColour) {
  cv::Mat rgb(4096, 4096, CV_8UC3);
  for (int i = 0; i < 1 << 24; ++i) {
    std::uint8_t* p = rgb.ptr<std::uint8_t>(0) + 3 * i;
    p[0] = static_cast<std::uint8_t>(i & 255);
    p[1] = static_cast<std::uint8_t>((i >> 8) & 255);
    p[2] = static_cast<std::uint8_t>(i >> 16);
  }
  cv::Mat yuv;
  cv::cvtColor(rgb, yuv, cv::COLOR_RGB2YUV);
  std::size_t mismatches = 0;
  for (int i = 0; i < 1 << 24; ++i) {
    const std::uint8_t* p = rgb.ptr<std::uint8_t>(0) + 3 * i;
    const std::uint8_t* q = yuv.ptr<std::uint8_t>(0) + 3 * i;
    const Yuv m = rgb_to_yuv(p[0], p[1], p[2]);
    mismatches += m.y != q[0] || m.u != q[1] || m.v != q[2];
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(ColourClasses, LearnWriteReadAndRefuseBadFiles) {
  test::Prng rng(5);
  std::vector<std::array<std::uint8_t, 3>> red;
  for (int i = 0; i < 2000; ++i) {
    red.push_back({static_cast<std::uint8_t>(180 + rng.below(40)),
                   static_cast<std::uint8_t>(20 + rng.below(30)),
                   static_cast<std::uint8_t>(20 + rng.below(30))});
  }
  red.push_back({255, 255, 255});  // one outlier, trimmed away
  auto cls = learn_colour_class("red", red);
  ASSERT_TRUE(cls.ok()) << cls.message();
  std::size_t inside = 0;
  for (const auto& p : red) inside += cls->contains(rgb_to_yuv(p[0], p[1], p[2]));
  EXPECT_GE(inside, red.size() * 98 / 100);
  EXPECT_FALSE(cls->contains(rgb_to_yuv(255, 255, 255)));
  EXPECT_FALSE(cls->contains(rgb_to_yuv(196, 196, 186)));  // the lab's floor
  EXPECT_FALSE(learn_colour_class("few", std::span(red).first(5)).ok());
  const std::string path =
      (std::filesystem::temp_directory_path() / "stepmap_classes.yaml").string();
  ASSERT_TRUE(write_colour_classes(path, {*cls}).ok());
  auto back = read_colour_classes(path);
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->size(), 1u);
  EXPECT_EQ((*back)[0].name, "red");
  EXPECT_EQ((*back)[0].lo, cls->lo);
  EXPECT_EQ((*back)[0].hi, cls->hi);
  std::ofstream(path) << "classes:\n  - {name: bad, y: [200, 100], u: [0, 255], v: [0, 255]}\n";
  auto inverted = read_colour_classes(path);
  ASSERT_FALSE(inverted.ok());
  EXPECT_NE(inverted.message().find("'bad' y"), std::string::npos) << inverted.message();
  std::ofstream(path) << "nothing: here\n";
  EXPECT_FALSE(read_colour_classes(path).ok());
  EXPECT_FALSE(read_colour_classes(path + ".missing").ok());
  std::filesystem::remove(path);
}

// Labels against OpenCV's connectedComponentsWithStats (8-connectivity): the same partition,
// numbered in raster order of first cells; areas and centroids agree.
TEST(Blobs, LabelsMatchOpenCvAndRasterOrder) {
  for (std::uint64_t seed : test::test_seeds({21, 22, 23})) {
    test::Prng rng(seed);
    const std::uint32_t w = 40 + rng.below(200), h = 30 + rng.below(150);
    std::vector<std::uint32_t> mask(std::size_t{w} * h, 0);
    cv::Mat m(static_cast<int>(h), static_cast<int>(w), CV_8UC1, cv::Scalar(0));
    // Random rectangles and specks, touching in places (diagonals included).
    for (int r = 0; r < 40; ++r) {
      const std::uint32_t x = rng.below(w), y = rng.below(h);
      const std::uint32_t rw = 1 + rng.below(20), rh = 1 + rng.below(20);
      for (std::uint32_t j = y; j < std::min(h, y + rh); ++j) {
        for (std::uint32_t i = x; i < std::min(w, x + rw); ++i) {
          mask[std::size_t{j} * w + i] = 1;
          m.at<std::uint8_t>(static_cast<int>(j), static_cast<int>(i)) = 1;
        }
      }
    }
    for (int s = 0; s < 200; ++s) {
      const std::uint32_t i = rng.below(w), j = rng.below(h);
      mask[std::size_t{j} * w + i] = 1;
      m.at<std::uint8_t>(static_cast<int>(j), static_cast<int>(i)) = 1;
    }
    std::uint32_t count = 0;
    const auto labels = label_components(mask, w, h, count);
    cv::Mat cv_labels, stats, centroids;
    const int cv_count =
        cv::connectedComponentsWithStats(m, cv_labels, stats, centroids, 8, CV_32S);
    ASSERT_EQ(static_cast<int>(count) + 1, cv_count) << "seed " << seed;
    // Same partition: a bijection between the two labellings.
    std::vector<int> to_cv(count + 1, -1);
    std::uint32_t next_first = 1;
    for (std::uint32_t j = 0; j < h; ++j) {
      for (std::uint32_t i = 0; i < w; ++i) {
        const std::uint32_t l = labels[std::size_t{j} * w + i];
        const int c = cv_labels.at<int>(static_cast<int>(j), static_cast<int>(i));
        ASSERT_EQ(l == 0, c == 0);
        if (l == 0) continue;
        if (to_cv[l] < 0) {
          ASSERT_EQ(l, next_first++) << "labels must appear in raster order";
          to_cv[l] = c;
        }
        ASSERT_EQ(to_cv[l], c) << "cell (" << i << ", " << j << ")";
      }
    }
    const GridSpec grid{0.0, 0.0, 1.0, w, h};
    const auto blobs = blob_moments(labels, count, grid);
    ASSERT_EQ(blobs.size(), count);
    for (const Blob& b : blobs) {
      const int c = to_cv[b.label];
      EXPECT_EQ(static_cast<int>(b.cells), stats.at<int>(c, cv::CC_STAT_AREA));
      // Cell centres are at i + 0.5 here, OpenCV's at i.
      EXPECT_NEAR(b.cx - 0.5, centroids.at<double>(c, 0), 1e-9);
      EXPECT_NEAR(b.cy - 0.5, centroids.at<double>(c, 1), 1e-9);
    }
  }
}

TEST(Blobs, PackedRunsLabelAsCellsDo) {
  // label_packed_runs against label_components on random masks: the label images equal exactly
  // (both number components in raster order of their first cells), and blob_moments over the
  // runs equals it over the cells to rounding (the sums are taken in closed form a run at a
  // time). Widths that are and are not multiples of 32, runs across word boundaries, and bits
  // set past the width (which must be ignored).
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    test::Prng rng(seed);
    const std::uint32_t w = seed % 4 == 0 ? 32 * (1 + rng.below(6)) : 1 + rng.below(200);
    const std::uint32_t h = 1 + rng.below(120);
    const std::uint32_t per_row = (w + 31) / 32;
    std::vector<std::uint32_t> cells(std::size_t{w} * h, 0), words(std::size_t{per_row} * h, 0);
    const double density = 0.05 + 0.6 * rng.uniform();
    for (std::uint32_t j = 0; j < h; ++j) {
      for (std::uint32_t i = 0; i < w; ++i) {
        if (rng.uniform() < density) {
          cells[std::size_t{j} * w + i] = 1;
          words[std::size_t{j} * per_row + i / 32] |= 1u << (i % 32);
        }
      }
      if (w % 32 != 0) words[std::size_t{j} * per_row + per_row - 1] |= 0xFFFFFFFFu << (w % 32);
    }
    std::uint32_t cell_count = 0, run_count = 0;
    const auto labels = label_components(cells, w, h, cell_count);
    const auto runs = label_packed_runs(words, w, h, run_count);
    ASSERT_EQ(run_count, cell_count) << "seed " << seed;
    const auto painted = labels_from_runs(runs, w, h);
    for (std::size_t c = 0; c < labels.size(); ++c) {
      ASSERT_EQ(painted[c], labels[c]) << "seed " << seed << " cell " << c % w << ", " << c / w;
    }
    const GridSpec grid{-0.3, 0.2, 0.01, w, h};
    std::vector<std::uint32_t> segment(cells.size());
    for (auto& v : segment) v = rng.below(5);
    const auto a = blob_moments(labels, cell_count, grid, segment);
    const auto b = blob_moments(runs, run_count, grid, segment);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].label, b[k].label);
      EXPECT_EQ(a[k].cells, b[k].cells);
      EXPECT_EQ(a[k].colour_class, b[k].colour_class);
      EXPECT_EQ(a[k].i0, b[k].i0);
      EXPECT_EQ(a[k].i1, b[k].i1);
      EXPECT_EQ(a[k].j0, b[k].j0);
      EXPECT_EQ(a[k].j1, b[k].j1);
      // Sums of up to 24 k cell centres of at most 2 m: 1e-9 m is far above their rounding.
      EXPECT_NEAR(a[k].cx, b[k].cx, 1e-9);
      EXPECT_NEAR(a[k].cy, b[k].cy, 1e-9);
      EXPECT_NEAR(a[k].area, b[k].area, 1e-12);
      // Axes and orientation come from the covariance, a difference of sums: looser, and the
      // heading only where the axes differ (a near-isotropic blob's heading is ill-posed, but
      // both then take the same minimum-area rectangle).
      EXPECT_NEAR(a[k].major_axis, b[k].major_axis, 1e-7);
      EXPECT_NEAR(a[k].minor_axis, b[k].minor_axis, 1e-7);
      if (a[k].major_axis > 1.01 * a[k].minor_axis) {
        EXPECT_NEAR(std::remainder(a[k].orientation - b[k].orientation, std::numbers::pi), 0.0,
                    1e-5);
      }
    }
  }
  // A span shorter than the mask is refused, not read past.
  std::uint32_t count = 7;
  const std::vector<std::uint32_t> short_words(3, 0xFFFFFFFFu);
  EXPECT_TRUE(label_packed_runs(short_words, 64, 2, count).empty());
  EXPECT_EQ(count, 0u);
}

TEST(Blobs, RectangleMoments) {
  // A 0.6 x 0.4 m rectangle rotated 20 degrees on a 1 cm grid, filled at cell centres.
  const GridSpec grid{-1.0, -1.0, 0.01, 200, 200};
  std::vector<std::uint32_t> mask(grid.cell_count(), 0);
  const double a = 20 * std::numbers::pi / 180;
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      const double x = grid.cell_centre_x(i) - 0.1, y = grid.cell_centre_y(j) + 0.05;
      const double u = x * std::cos(a) + y * std::sin(a), v = -x * std::sin(a) + y * std::cos(a);
      mask[grid.index(i, j)] = std::abs(u) < 0.3 && std::abs(v) < 0.2;
    }
  }
  std::uint32_t count = 0;
  const auto labels = label_components(mask, grid.width, grid.height, count);
  ASSERT_EQ(count, 1u);
  const auto blobs = blob_moments(labels, count, grid);
  EXPECT_NEAR(blobs[0].cx, 0.1, 0.002);
  EXPECT_NEAR(blobs[0].cy, -0.05, 0.002);
  EXPECT_NEAR(blobs[0].major_axis, 0.6, 0.005);
  EXPECT_NEAR(blobs[0].minor_axis, 0.4, 0.005);
  EXPECT_NEAR(blobs[0].orientation, a, 0.005);
  EXPECT_NEAR(blobs[0].area, 0.24, 0.003);
}

// Morphology against OpenCV's erode/dilate (rectangular element, default anchor and border).
TEST(CameraReference, OpeningMatchesOpenCv) {
  test::Prng rng(31);
  for (int t = 0; t < 12; ++t) {
    const std::uint32_t w = 20 + rng.below(100), h = 20 + rng.below(80);
    const std::uint32_t kx = 1 + rng.below(8), ky = 1 + rng.below(8);
    std::vector<std::uint32_t> segment(std::size_t{w} * h);
    cv::Mat m(static_cast<int>(h), static_cast<int>(w), CV_8UC1);
    for (std::size_t i = 0; i < segment.size(); ++i) {
      const double u = rng.uniform();
      segment[i] = u < 0.1 ? 0 : (u < 0.55 ? 1 : 2 + rng.below(3));
      m.data[i] = segment[i] >= 2 ? 1 : 0;
    }
    const auto opened = reference::open_obstacles(segment, w, h, kx, ky);
    cv::Mat e, d;
    const cv::Mat element = cv::getStructuringElement(
        cv::MORPH_RECT, cv::Size(static_cast<int>(kx), static_cast<int>(ky)));
    cv::erode(m, e, element);
    cv::dilate(e, d, element);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < opened.size(); ++i) differ += opened[i] != d.data[i];
    EXPECT_EQ(differ, 0u) << w << "x" << h << " element " << kx << "x" << ky;
  }
}

class CameraConformance : public test::VulkanTest {};

// Class values a cell (grid order) as the device mosaic's class layer holds them: a byte a cell,
// kernels::class_layer_row_words words a row; the padding past the width is 0xA5.
std::vector<std::uint32_t> pack_class_layer(const std::vector<std::uint32_t>& values,
                                            const GridSpec& grid) {
  const std::size_t row_bytes = std::size_t{kernels::class_layer_row_words(grid.width)} * 4;
  std::vector<std::uint8_t> bytes(row_bytes * grid.height, 0xA5);
  for (std::uint32_t j = 0; j < grid.height; ++j) {
    for (std::uint32_t i = 0; i < grid.width; ++i) {
      bytes[j * row_bytes + i] = static_cast<std::uint8_t>(values[grid.index(i, j)]);
    }
  }
  std::vector<std::uint32_t> words(bytes.size() / 4);
  std::memcpy(words.data(), bytes.data(), bytes.size());
  return words;
}

TEST_F(CameraConformance, RandomMosaicsSegmentOpenAndOccupancyExact) {
  for (std::uint64_t seed : test::test_seeds({41, 42, 43, 44, 45, 46})) {
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    test::Prng rng(seed);
    const double res = rng.uniform() < 0.5 ? 0.01 : 0.02;
    const GridSpec grid{rng.uniform(-3, 0), rng.uniform(-3, 0), res, 37 + rng.below(300),
                        29 + rng.below(250)};
    // Colour classes: boxes around a few random colours; the mosaic: blobs of those colours,
    // floor-like noise elsewhere, and never-seen holes.
    std::vector<ColourClass> classes;
    std::vector<std::array<std::uint8_t, 3>> centres;
    const std::uint32_t n_classes = 1 + rng.below(static_cast<std::uint32_t>(kMaxColourClasses));
    for (std::uint32_t k = 0; k < n_classes; ++k) {
      const std::array<std::uint8_t, 3> c{rng.byte(), rng.byte(), rng.byte()};
      centres.push_back(c);
      std::vector<std::array<std::uint8_t, 3>> samples;
      for (int s = 0; s < 200; ++s) {
        samples.push_back(
            {static_cast<std::uint8_t>(std::clamp(c[0] + int(rng.below(21)) - 10, 0, 255)),
             static_cast<std::uint8_t>(std::clamp(c[1] + int(rng.below(21)) - 10, 0, 255)),
             static_cast<std::uint8_t>(std::clamp(c[2] + int(rng.below(21)) - 10, 0, 255))});
      }
      classes.push_back(*learn_colour_class("c" + std::to_string(k), samples));
    }
    // Now and then a class whose box holds the first one's: a colour of both is the first's (the
    // kernel's class table must keep the order), one only in the wider box the second's.
    if (classes.size() < kMaxColourClasses && rng.uniform() < 0.5) {
      ColourClass wide = classes.front();
      wide.name = "wide";
      for (std::size_t ch = 0; ch < 3; ++ch) {
        wide.lo[ch] = static_cast<std::uint8_t>(std::max(0, wide.lo[ch] - 6));
        wide.hi[ch] = static_cast<std::uint8_t>(std::min(255, wide.hi[ch] + 6));
      }
      classes.insert(classes.begin() + 1, wide);
    }
    const std::uint32_t pitch = kernels::mosaic_row_pitch(grid.width);
    std::vector<std::uint32_t> rgba(std::size_t{pitch} * grid.height, 0xDEADBEEFu);
    std::vector<std::uint32_t> seen(rgba.size(), 0xFFFFFFFFu);
    for (std::uint32_t j = 0; j < grid.height; ++j) {
      for (std::uint32_t i = 0; i < grid.width; ++i) {
        const std::size_t m = std::size_t{j} * pitch + i;
        if (rng.uniform() < 0.1) continue;  // never seen
        seen[m] = rng.below(50);
        const bool blob = ((i / 9) + (j / 7)) % 3 == 0 || rng.uniform() < 0.05;
        if (blob) {
          const auto& c = centres[(i / 9 + j / 7) % centres.size()];
          rgba[m] = pack_rgba(c[0], c[1], c[2]);
        } else {
          rgba[m] = pack_rgba(rng.byte(), rng.byte(), rng.byte());
        }
      }
    }
    // Robot boxes standing on the grid, some tilted.
    std::vector<BodyBox> body;
    for (std::uint32_t b = 0; b < rng.below(8); ++b) {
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
    struct {
      std::uint32_t open_x = 3, open_y = 3;
      float body_margin = 0.03f;
    } options;
    // Small elements, and now and then large ones (up to 63: shifts across whole words).
    options.open_x = rng.uniform() < 0.3 ? 20 + rng.below(44) : 1 + rng.below(6);
    options.open_y = rng.uniform() < 0.3 ? 20 + rng.below(44) : 1 + rng.below(6);
    options.body_margin = static_cast<float>(rng.uniform(0, 0.05));
    // Occupancy at a coarser, a finer and an offset non-integer resolution.
    const double coarse_res =
        res * (rng.uniform() < 0.3 ? 0.7 : (rng.uniform() < 0.5 ? 5.0 : 2.37));
    GridSpec occ{grid.x0 + rng.uniform(-0.3, 0.3), grid.y0 + rng.uniform(-0.3, 0.3), coarse_res,
                 static_cast<std::uint32_t>(grid.width_m() / coarse_res) + 3,
                 static_cast<std::uint32_t>(grid.height_m() / coarse_res) + 2};
    // And every third seed on the mosaic's own grid, which the dilation writes itself.
    if (seed % 3 == 0) occ = grid;

    vk::Context& c = ctx();
    auto mosaic = kernels::DeviceFloorMosaic::create(c, grid, classes);
    ASSERT_TRUE(mosaic.ok());
    // The chain as mapping/camera_path.cpp assembles it: segment, open in place, occupancy.
    auto segment = kernels::SegmentFloorKernel::create(c, *mosaic, options.body_margin);
    ASSERT_TRUE(segment.ok()) << segment.message();
    auto occupancy = kernels::OccupancyFromMaskKernel::create(c, grid, occ, segment->mask(),
                                                              segment->seen_bits());
    ASSERT_TRUE(occupancy.ok()) << occupancy.message();
    auto morph = kernels::MorphMaskKernel::create(c, grid, segment->mask(), segment->seen_bits(),
                                                  occupancy->occupancy_buffer(), options.open_x,
                                                  options.open_y);
    ASSERT_TRUE(morph.ok()) << morph.message();
    EXPECT_EQ(occupancy->written_by_dilation(), seed % 3 == 0);
    auto rec = vk::FrameRecorder::create(c);
    ASSERT_TRUE(rec.ok() && rec->begin().ok());
    ASSERT_TRUE(rec->upload(mosaic->rgba(), std::as_bytes(std::span(rgba))).ok());
    ASSERT_TRUE(rec->upload(mosaic->last_seen(), std::as_bytes(std::span(seen))).ok());
    // The class layer as the warp leaves it (each colour's class, which
    // WarpConformance.ClassLayerHoldsEachWrittenColoursClass checks against the same reference):
    // here from the reference without the robot, so the kernels' part is the robot's footprint,
    // the packing, the opening and the occupancy. Bytes past the width hold junk, which the
    // segmentation must ignore.
    const auto classes_only =
        reference::segment_floor(rgba, seen, pitch, grid, classes, {}, options.body_margin);
    const auto class_layer = pack_class_layer(classes_only, grid);
    ASSERT_TRUE(rec->upload(mosaic->class_layer(), std::as_bytes(std::span(class_layer))).ok());
    const Status recorded = segment->record(*rec, body);
    ASSERT_TRUE(recorded.ok()) << recorded.message();
    ASSERT_TRUE(morph->record(*rec, occupancy->written_by_dilation()).ok());
    ASSERT_TRUE(occupancy->record(*rec).ok());
    ASSERT_TRUE(segment->record_download_mask(*rec).ok());
    ASSERT_TRUE(segment->record_download_segment(*rec).ok());
    ASSERT_TRUE(occupancy->record_download(*rec).ok());
    ASSERT_TRUE(rec->submit_and_wait().ok());

    const auto k_segment = segment->segment();
    const auto ref_segment =
        reference::segment_floor(rgba, seen, pitch, grid, classes, body, options.body_margin);
    std::size_t excused = 0, obstacles = 0, under_robot = 0;
    for (std::uint32_t j = 0; j < grid.height; ++j) {
      for (std::uint32_t i = 0; i < grid.width; ++i) {
        const std::size_t cell = grid.index(i, j);
        obstacles += ref_segment[cell] >= reference::kSegmentClass0;
        const double d = reference::depth_under_body(grid.cell_centre_x(i), grid.cell_centre_y(j),
                                                     body, options.body_margin);
        under_robot += d > 0;
        if (k_segment[cell] != ref_segment[cell] && std::abs(d) < 1e-4) {
          ++excused;
          continue;
        }
        ASSERT_EQ(k_segment[cell], ref_segment[cell]) << "cell (" << i << ", " << j << ")";
      }
    }
    EXPECT_GT(obstacles, grid.cell_count() / 10);
    EXPECT_LE(excused, 2u);
    std::printf(
        "  %ux%u cells, %u classes, %zu obstacle cells, %zu under %zu robot boxes, "
        "opening %ux%u, occupancy %ux%u at %.4f m; %zu excused\n",
        grid.width, grid.height, static_cast<unsigned>(classes.size()), obstacles, under_robot,
        body.size(), options.open_x, options.open_y, occ.width, occ.height, occ.resolution,
        excused);
    // The rest on the kernel's own segment layer: exact.
    const auto ref_mask = reference::open_obstacles(k_segment, grid.width, grid.height,
                                                    options.open_x, options.open_y);
    const auto k_mask = kernels::unpack_mask(segment->mask_words(), grid);
    for (std::size_t cell = 0; cell < ref_mask.size(); ++cell) {
      ASSERT_EQ(k_mask[cell], ref_mask[cell]) << "mask cell " << cell;
    }
    const auto ref_occ = reference::occupancy_from_mask(ref_mask, k_segment, grid, occ);
    const auto k_occ = occupancy->occupancy_values();
    std::size_t occupied = 0;
    for (std::size_t cell = 0; cell < ref_occ.size(); ++cell) {
      ASSERT_EQ(k_occ[cell], ref_occ[cell]) << "occupancy cell " << cell;
      occupied += ref_occ[cell] == 100;
    }
    if (options.open_x < 20 && options.open_y < 20) {
      EXPECT_GT(occupied, 0u);  // large elements may open everything away
    }
  }
}

TEST_F(CameraConformance, BadInputIsRefused) {
  const GridSpec grid{0, 0, 0.01, 50, 40};
  vk::Context& c = ctx();
  ColourClass red;
  auto plain = kernels::DeviceFloorMosaic::create(c, grid);
  ASSERT_TRUE(plain.ok());
  const auto unclassified = kernels::SegmentFloorKernel::create(c, *plain);
  ASSERT_FALSE(unclassified.ok());
  EXPECT_NE(unclassified.message().find("no colour classes"), std::string::npos);
  const std::vector<ColourClass> too_many(kMaxColourClasses + 1, red);
  EXPECT_FALSE(kernels::DeviceFloorMosaic::create(c, grid, too_many).ok());
  auto mosaic = kernels::DeviceFloorMosaic::create(c, grid, std::span(&red, 1));
  ASSERT_TRUE(mosaic.ok());
  EXPECT_FALSE(kernels::SegmentFloorKernel::create(c, *mosaic, -1.0f).ok());
  auto k = kernels::SegmentFloorKernel::create(c, *mosaic);
  ASSERT_TRUE(k.ok()) << k.message();
  auto occupancy =
      kernels::OccupancyFromMaskKernel::create(c, grid, grid, k->mask(), k->seen_bits());
  ASSERT_TRUE(occupancy.ok()) << occupancy.message();
  EXPECT_FALSE(kernels::MorphMaskKernel::create(c, grid, k->mask(), k->seen_bits(),
                                                occupancy->occupancy_buffer(), 0, 3)
                   .ok());
  EXPECT_FALSE(kernels::MorphMaskKernel::create(c, grid, k->mask(), k->seen_bits(),
                                                occupancy->occupancy_buffer(), 3, 64)
                   .ok());
  GridSpec bad = grid;
  bad.resolution = -1;
  EXPECT_FALSE(
      kernels::OccupancyFromMaskKernel::create(c, grid, bad, k->mask(), k->seen_bits()).ok());
  auto rec = vk::FrameRecorder::create(c);
  ASSERT_TRUE(rec.ok() && rec->begin().ok());
  std::vector<BodyBox> body(kernels::SegmentFloorKernel::kMaxRobotBoxes + 1);
  EXPECT_FALSE(k->record(*rec, body).ok());
  body.resize(1);
  body[0].T_world_box.translation().x() = std::nan("");
  EXPECT_FALSE(k->record(*rec, body).ok());
  EXPECT_TRUE(rec->submit_and_wait().ok());
}

}  // namespace
}  // namespace stepmap
