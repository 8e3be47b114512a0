#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/floor_mosaic.h"
#include "stepmap/core/frame_checks.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/image.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/point_cloud.h"
#include "stepmap/core/pose.h"
#include "temp_dir.h"

namespace stepmap {
namespace {

TEST(GridSpec, ParsesExtentAndRoundsCells) {
  auto g = parse_grid("-2,-1.5,4,3,0.01");
  ASSERT_TRUE(g.ok()) << g.message();
  EXPECT_EQ(g->width, 400u);
  EXPECT_EQ(g->height, 300u);
  EXPECT_DOUBLE_EQ(g->cell_centre_x(0), -1.995);
  EXPECT_DOUBLE_EQ(g->cell_centre_y(299), -1.5 + 299.5 * 0.01);
  EXPECT_EQ(g->index(3, 2), 2u * 400u + 3u);
  // 1.006 / 0.01 rounds to 101 (not truncated to 100).
  EXPECT_EQ(parse_grid("0,0,1.006,1,0.01")->width, 101u);
}

// A cell's safety margin is a disc: at 0.15 m on a 0.1 m grid, its 8 neighbours (at most
// 0.141 m away) are taken, the next ring (0.2 m) is not; unknown cells inside it become occupied.
TEST(OccupancyGrid, InflateOccupiedGrowsADisc) {
  OccupancyGrid map = OccupancyGrid::filled(GridSpec{0, 0, 0.1, 10, 10}, kOccFree);
  map.cells[map.grid.index(5, 5)] = kOccOccupied;
  map.cells[map.grid.index(4, 5)] = kOccUnknown;
  map.cells[map.grid.index(0, 0)] = kOccUnknown;
  inflate_occupied(map, 0.15);
  std::size_t occupied = 0;
  for (std::uint32_t j = 0; j < 10; ++j) {
    for (std::uint32_t i = 0; i < 10; ++i) {
      const bool near =
          std::max(std::abs(static_cast<int>(i) - 5), std::abs(static_cast<int>(j) - 5)) <= 1;
      EXPECT_EQ(map.cells[map.grid.index(i, j)] == kOccOccupied, near) << i << "," << j;
      occupied += map.cells[map.grid.index(i, j)] == kOccOccupied;
    }
  }
  EXPECT_EQ(occupied, 9u);
  EXPECT_EQ(map.cells[map.grid.index(0, 0)], kOccUnknown);
  inflate_occupied(map, 0.0);  // no margin: unchanged
  EXPECT_EQ(map.cells[map.grid.index(7, 5)], kOccFree);
}

TEST(GridSpec, RejectsBadText) {
  EXPECT_FALSE(parse_grid("1,2,3").ok());
  EXPECT_FALSE(parse_grid("a,0,1,1,0.1").ok());
  EXPECT_FALSE(parse_grid("0,0,1,1,0").ok());
  EXPECT_FALSE(parse_grid("0,0,-1,1,0.1").ok());
  EXPECT_FALSE(parse_grid("0,0,1000,1,0.01").ok());  // 100000 cells: over the limit
  auto bad = parse_grid("0,0,1,1,nan");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("resolution"), std::string::npos);
}

TEST(Camera, DistortionFromOpenCvVectors) {
  const double five[] = {0.1, -0.2, 0.001, 0.002, 0.05};
  auto d = distortion_from_opencv(five);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->k3, 0.05);
  EXPECT_EQ(d->p2, 0.002);
  const double three[] = {0.1, 0.2, 0.3};
  EXPECT_FALSE(distortion_from_opencv(three).ok());
  double twelve[12] = {0.1};
  EXPECT_TRUE(distortion_from_opencv(twelve).ok());
  twelve[9] = 0.01;  // thin prism s2
  auto refused = distortion_from_opencv(twelve);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("thin prism"), std::string::npos);
}

TEST(Camera, FoldRadiusIsWhereRadialMapStopsIncreasing) {
  Distortion barrel;
  barrel.k1 = -0.35;  // g(r) = r - 0.35 r^3 peaks at r = 1/sqrt(1.05)
  const double fold = fold_radius_sq(barrel);
  EXPECT_NEAR(fold, 1.0 / 1.05, 1e-6);
  auto g = [&](double r) {
    return r * radial_factor(barrel, r * r);
  };
  const double r = std::sqrt(fold);
  EXPECT_GT(g(r), g(r * 0.99));
  EXPECT_GT(g(r), g(r * 1.01));

  Distortion none;
  EXPECT_TRUE(std::isinf(fold_radius_sq(none)));
  Distortion pincushion;
  pincushion.k1 = 0.2;
  EXPECT_TRUE(std::isinf(fold_radius_sq(pincushion)));

  // Rational model whose denominator reaches zero at r^2 = 2.
  Distortion pole;
  pole.k4 = -0.5;
  EXPECT_LE(fold_radius_sq(pole), 2.0);
}

TEST(Camera, ValidateRejectsBadModels) {
  CameraModel c{640, 480, 500, 500, 320, 240, {}};
  EXPECT_TRUE(validate(c).ok());
  auto bad = c;
  bad.fx = 0;
  EXPECT_FALSE(validate(bad).ok());
  bad = c;
  bad.width = 0;
  EXPECT_FALSE(validate(bad).ok());
  bad = c;
  bad.distortion.k2 = NAN;
  EXPECT_FALSE(validate(bad).ok());
}

TEST(Pose, LookAtBuildsOpticalFrame) {
  auto T = look_at({0, 0, 1}, {1, 0, 0});
  ASSERT_TRUE(T.ok());
  EXPECT_TRUE(validate_pose(*T, "T").ok());
  // The optical axis (camera z) points at the target; image x is level; image y points down.
  const Eigen::Vector3d z = T->linear().col(2);
  EXPECT_NEAR((z - Eigen::Vector3d(1, 0, -1).normalized()).norm(), 0, 1e-12);
  EXPECT_NEAR(T->linear().col(0).z(), 0, 1e-12);
  EXPECT_LT(T->linear().col(1).z(), 0);
  EXPECT_FALSE(look_at({0, 0, 1}, {0, 0, 0}).ok());  // straight down: heading undefined
}

TEST(Pose, ValidateRejectsDegeneratePoses) {
  Pose p = Pose::Identity();
  EXPECT_TRUE(validate_pose(p, "p").ok());
  p.linear()(0, 0) = 2.0;
  EXPECT_FALSE(validate_pose(p, "p").ok());
  p = Pose::Identity();
  p.linear() = -Eigen::Matrix3d::Identity();  // a reflection
  EXPECT_FALSE(validate_pose(p, "p").ok());
  p = Pose::Identity();
  p.translation().x() = NAN;
  auto s = validate_pose(p, "T_world_cam");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("T_world_cam"), std::string::npos);
}

TEST(FrameChecks, NameWhatIsWrong) {
  CameraModel cam{64, 48, 50, 50, 32, 24, {}};
  GridSpec grid{0, 0, 0.1, 10, 10};
  ImageRGB8 image(64, 48);
  Pose T = look_at({0, 0, 1}, {1, 0, 0}).value();
  EXPECT_TRUE(check_floor_camera_frame(cam, image, T, grid).ok());

  ImageRGB8 small(32, 48);
  auto s = check_floor_camera_frame(cam, small, T, grid);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("32x48"), std::string::npos);

  ImageRGB8View truncated(64, 48, std::span(image.pixels).first(100));
  EXPECT_FALSE(check_floor_camera_frame(cam, truncated, T, grid).ok());

  Pose below = T;
  below.translation().z() = -0.1;
  s = check_floor_camera_frame(cam, image, below, grid);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("above the floor"), std::string::npos);
}

// The word-wise expansion (four pixels from three words) and its byte-wise tail give R, G, B, 0
// for every pixel, whatever the count's remainder by four, and never write past the pixels.
TEST(Image, RgbExpandsToRgbxAtEveryLength) {
  for (std::size_t n : {0u, 1u, 3u, 4u, 5u, 7u, 8u, 13u, 640u}) {
    std::vector<std::uint8_t> rgb(3 * n);
    for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(37 * i + 11);
    std::vector<std::byte> rgbx(4 * n + 4, std::byte{0xAB});
    expand_rgb8_to_rgbx8(rgb, std::span(rgbx).first(4 * n));
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < 3; ++c) {
        ASSERT_EQ(std::to_integer<std::uint8_t>(rgbx[4 * i + c]), rgb[3 * i + c])
            << n << " pixels, pixel " << i << " channel " << c;
      }
      ASSERT_EQ(std::to_integer<std::uint8_t>(rgbx[4 * i + 3]), 0u);
    }
    for (std::size_t b = 4 * n; b < rgbx.size(); ++b) ASSERT_EQ(rgbx[b], std::byte{0xAB});
  }
}

TEST(FloorMosaic, DisplayImagePutsHighestYOnTop) {
  FloorMosaic m = FloorMosaic::blank(GridSpec{0, 0, 1, 2, 2});
  m.rgba[m.grid.index(0, 1)] = pack_rgba(10, 20, 30);  // top-left cell in the map
  m.last_seen[m.grid.index(0, 1)] = 0;
  const ImageRGB8 img = mosaic_to_image(m, 7);
  EXPECT_EQ(img.at(0, 0)[0], 10);
  EXPECT_EQ(img.at(0, 0)[2], 30);
  EXPECT_EQ(img.at(0, 1)[0], 7);  // never seen
  EXPECT_EQ(m.seen_cells(), 1u);
}

TEST(PointCloud, PlyRoundTripSkipsInvalidPointsAndRefusesTruncation) {
  const std::string path = (std::filesystem::temp_directory_path() / "stepmap_cloud.ply").string();
  {
    auto writer = PlyWriter::open(path);
    ASSERT_TRUE(writer.ok()) << writer.message();
    const std::array<float, 4> frame1[] = {{1, 2, 3, 1}, {0, 0, 0, 0}, {-1.5f, 0.25f, 0.125f, 1}};
    const std::array<float, 4> frame2[] = {{4, 5, 6, 1}};
    ASSERT_TRUE(writer->append(frame1).ok());
    ASSERT_TRUE(writer->append(frame2).ok());
    EXPECT_EQ(writer->count(), 3u);
    ASSERT_TRUE(writer->close().ok());
  }
  auto points = read_ply_points(path);
  ASSERT_TRUE(points.ok()) << points.message();
  ASSERT_EQ(points->size(), 3u);
  EXPECT_EQ((*points)[1], (std::array<float, 3>{-1.5f, 0.25f, 0.125f}));
  EXPECT_EQ((*points)[2], (std::array<float, 3>{4, 5, 6}));
  // Cut short by one coordinate: refused, with the reason.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 4);
  auto truncated = read_ply_points(path);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.message().find("truncated"), std::string::npos) << truncated.message();
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                         "property float y\nproperty float z\nend_header\n1 2 3\n";
  auto ascii = read_ply_points(path);
  ASSERT_FALSE(ascii.ok());
  EXPECT_NE(ascii.message().find("binary_little_endian"), std::string::npos) << ascii.message();
  EXPECT_FALSE(read_ply_points(path + ".missing").ok());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace stepmap

namespace stepmap {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::size_t leftovers(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    n += e.path().filename().string().find(".partial-") != std::string::npos;
  return n;
}

// core/atomic_file.h: a write that fails halfway leaves the earlier file whole and no temporary;
// the error names the target. Every writer of core/ goes through it.
TEST(AtomicFile, AFailedWriteLeavesTheTargetAsItWas) {
  test::TempDir dir("atomic");
  const std::string target = dir / "map.yaml";
  ASSERT_TRUE(write_text_atomically(target, "one\n"));
  const Status failed = write_atomically(target, [](const std::string& temporary) -> Status {
    std::ofstream(temporary) << "tw";  // half a file, then the writer gives up
    return make_error(temporary + ": disk full");
  });
  ASSERT_FALSE(failed);
  EXPECT_EQ(failed.message(), target + ": disk full");
  EXPECT_EQ(read_all(target), "one\n");
  EXPECT_EQ(leftovers(dir.path), 0u);

  // A PNG onto a folder: the rename fails, the folder stays, the temporary goes.
  const std::string folder = dir / "taken.png";
  std::filesystem::create_directories(std::filesystem::path(folder) / "inside");
  ImageRGB8 image(4, 3);
  const Status onto_folder = write_png(folder, image);
  ASSERT_FALSE(onto_folder);
  EXPECT_NE(onto_folder.message().find(folder), std::string::npos) << onto_folder.message();
  EXPECT_TRUE(std::filesystem::is_directory(std::filesystem::path(folder) / "inside"));
  EXPECT_EQ(leftovers(dir.path), 0u);

  // The map writers: image and YAML each whole, under their final names only.
  OccupancyGrid map = OccupancyGrid::filled(*grid_from_extent(0, 0, 1, 1, 0.1), 0);
  ASSERT_TRUE(write_occupancy_map(dir / "occupancy.yaml", map));
  EXPECT_TRUE(read_occupancy_map(dir / "occupancy.yaml"));
  EXPECT_EQ(leftovers(dir.path), 0u);
}

}  // namespace
}  // namespace stepmap
