// The camera path after the warp, kernel against reference: shaders/segment_floor.comp,
// morph_mask.comp and occupancy_from_mask.comp against reference/segment_floor.cpp, morph_mask.cpp
// and occupancy_from_mask.cpp on random mosaics, colour classes, robot boxes, structuring elements
// and occupancy grids; the CPU labelling (core/blobs.h) against OpenCV; YUV against OpenCV on every
// colour.
//
// The kernels' cases, comparisons and tolerances are conformance/segment_floor.h's.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "prng.h"
#include "stepmap/conformance/segment_floor.h"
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

// The suite's cases (conformance/segment_floor.h: stepmap conformance runs the same), every third
// with the occupancy on the mosaic's own grid, which the dilation writes itself; each kernel's
// measures, and that the case exercised the chain: obstacles on a tenth of the cells at least,
// and occupied cells unless a large element opened everything away.
TEST_F(CameraConformance, RandomMosaicsSegmentOpenAndOccupancyExact) {
  for (std::uint64_t seed : test::test_seeds({41, 42, 43, 44, 45, 46})) {
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    test::Prng rng(seed);
    const conformance::CameraCase c = conformance::random_camera_case(rng, seed % 3 == 0);
    auto out = conformance::run_camera_kernels(ctx(), c);
    ASSERT_TRUE(out.ok()) << out.message();
    for (const auto& measures :
         {conformance::segment_floor_measures(c, *out), conformance::morph_mask_measures(c, *out),
          conformance::occupancy_from_mask_measures(c, *out)}) {
      for (const auto& m : measures) EXPECT_LE(m.value, m.limit) << m.name;
    }
    std::size_t obstacles = 0, occupied = 0;
    for (const auto v : out->segment) obstacles += v >= reference::kSegmentClass0;
    for (const auto v : out->occupancy) occupied += v == 100;
    std::printf(
        "  %ux%u cells, %zu classes, %zu obstacle cells, %zu robot boxes, opening %ux%u, "
        "occupancy %ux%u at %.4f m\n",
        c.grid.width, c.grid.height, c.classes.size(), obstacles, c.body.size(), c.open_x, c.open_y,
        c.occupancy.width, c.occupancy.height, c.occupancy.resolution);
    EXPECT_GT(obstacles, c.grid.cell_count() / 10);
    if (c.open_x < 20 && c.open_y < 20) {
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
