// Hostile and damaged input to every reader in core/ (issue 26): each crafted file is small and
// written here, and each must give an error that names the file (and the field, where there is
// one) without an exception, an abort or an allocation the file does not pay for.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "stepmap/core/calibration_file.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/file_checks.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/mocap.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/point_cloud.h"
#include "stepmap/core/recording.h"
#include "stepmap/core/robot_model.h"
#include "temp_dir.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void write_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  write_file(path, std::string(bytes.begin(), bytes.end()));
}

// The reader's message, or "(ok)" when it accepted the file.
template <class R>
std::string error_of(const R& result) {
  return result.ok() ? std::string("(ok)") : result.message();
}

// The reader refused, and its message names the file and says `what`.
#define EXPECT_REFUSED(result, file, what)                                                        \
  do {                                                                                            \
    const auto& result_ = (result);                                                               \
    const std::string message_ = error_of(result_);                                               \
    EXPECT_FALSE(result_.ok()) << "accepted " << (file);                                          \
    EXPECT_NE(message_.find(file), std::string::npos) << message_;                                \
    EXPECT_NE(message_.find(what), std::string::npos) << "no '" << (what) << "' in " << message_; \
  } while (false)

// --- C3D ---------------------------------------------------------------------------------------

void put_u16(std::vector<std::uint8_t>& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_f32(std::vector<std::uint8_t>& b, std::size_t at, float v) {
  const auto u = std::bit_cast<std::uint32_t>(v);
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(u >> (8 * i));
}

struct C3dParameter {
  std::string name;
  std::int8_t type;  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<std::uint8_t> dimensions;
  std::vector<std::uint8_t> data;
};

// An Intel float C3D: the header block, one parameter block (group POINT and `parameters`), then
// `data_bytes` zero bytes of frames from block 3.
std::vector<std::uint8_t> make_c3d(std::uint16_t points, std::uint16_t first_frame,
                                   std::uint16_t last_frame,
                                   const std::vector<C3dParameter>& parameters,
                                   std::size_t data_bytes) {
  std::vector<std::uint8_t> b(1024, 0);
  b[0] = 2;
  b[1] = 0x50;
  put_u16(b, 2, points);
  put_u16(b, 6, first_frame);
  put_u16(b, 8, last_frame);
  put_f32(b, 12, -1.0f);  // float data
  put_u16(b, 16, 3);      // data start block
  put_f32(b, 20, 100.0f);
  b[512 + 1] = 0x50;
  b[512 + 2] = 1;   // parameter blocks
  b[512 + 3] = 84;  // Intel
  std::size_t pos = 516;
  auto entry = [&](const std::string& name, std::int8_t id, std::vector<std::uint8_t> body,
                   bool last) {
    b[pos] = static_cast<std::uint8_t>(name.size());
    b[pos + 1] = static_cast<std::uint8_t>(id);
    std::memcpy(&b[pos + 2], name.data(), name.size());
    const std::size_t offset_at = pos + 2 + name.size();
    body.push_back(0);  // description length
    put_u16(b, offset_at, last ? 0 : static_cast<std::uint16_t>(2 + body.size()));
    std::memcpy(&b[offset_at + 2], body.data(), body.size());
    pos = offset_at + 2 + body.size();
  };
  entry("POINT", -1, {}, parameters.empty());
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const C3dParameter& p = parameters[i];
    std::vector<std::uint8_t> body = {static_cast<std::uint8_t>(p.type),
                                      static_cast<std::uint8_t>(p.dimensions.size())};
    body.insert(body.end(), p.dimensions.begin(), p.dimensions.end());
    body.insert(body.end(), p.data.begin(), p.data.end());
    entry(p.name, 1, body, i + 1 == parameters.size());
  }
  b.resize(1024 + data_bytes, 0);
  return b;
}

TEST(HostileInput, C3dHeaderSizesAreCheckedBeforeAllocating) {
  TempDir dir("c3d");
  // 65535 frames of 65535 points (68 GB of point data) claimed by a 2 KB file: refused at once.
  const std::string huge = dir / "huge.c3d";
  write_file(huge, make_c3d(65535, 1, 65535, {}, 1024));
  auto file = read_c3d(huge);
  EXPECT_REFUSED(file, huge, "truncated");
  EXPECT_NE(error_of(file).find("frame 1 of 1..65535"), std::string::npos) << error_of(file);

  // A first frame of 0 would wrap `first_frame - 1`.
  const std::string zero = dir / "zero.c3d";
  write_file(zero, make_c3d(1, 0, 0, {}, 512));
  EXPECT_REFUSED(read_c3d(zero), zero, "first frame 0");

  // Ten dimensions of 128 multiply to 2^70, which wraps to 0 in 64 bits and passed the size
  // check; overflow-checked, the parameter is refused by name.
  const std::string wrapped = dir / "wrapped.c3d";
  write_file(wrapped,
             make_c3d(1, 1, 1, {{"USED", 2, std::vector<std::uint8_t>(10, 128), {1, 0}}}, 512));
  EXPECT_REFUSED(read_c3d(wrapped), wrapped, "'USED'");

  // A float POINT:USED of 1e30 (cast to uint16_t unchecked before) is only a disagreement.
  std::vector<std::uint8_t> used(4);
  put_f32(used, 0, 1e30f);
  const std::string odd = dir / "odd.c3d";
  write_file(odd, make_c3d(1, 1, 2, {{"USED", 4, {}, used}}, 512));
  auto read = read_c3d(odd);
  ASSERT_TRUE(read.ok()) << read.message();
  EXPECT_EQ(read->trial.frame_count(), 2u);
  std::string notes;
  for (const auto& n : read->notes) notes += n + "\n";
  EXPECT_NE(notes.find("POINT:USED"), std::string::npos) << notes;
}

// --- TRC ---------------------------------------------------------------------------------------

std::string trc_header(const std::string& frames, const std::string& markers) {
  return "PathFileType\t4\t(X/Y/Z)\tt.trc\n"
         "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
         "100\t100\t" +
         frames + "\t" + markers + "\tmm\n";
}

TEST(HostileInput, TrcCountsAreRangeCheckedAndMemoryIsBounded) {
  const std::string rows =
      "Frame#\tTime\tA\t\t\tB\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
      "1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n";
  // Header counts out of every integer type's range: notes, not casts.
  auto file = parse_trc(trc_header("1e300", "-1e300") + rows, "counts.trc");
  ASSERT_TRUE(file.ok()) << file.message();
  std::string notes;
  for (const auto& n : file->notes) notes += n + "\n";
  EXPECT_NE(notes.find("NumFrames 1e+300"), std::string::npos) << notes;
  EXPECT_NE(notes.find("NumMarkers -1e+300"), std::string::npos) << notes;
  // A Frame# beyond uint32 (or negative) is refused with its line and field.
  for (const char* frame : {"1e300", "4294967296", "-1"}) {
    std::string text = trc_header("2", "2") + rows;
    text.replace(text.rfind("2\t0.01"), 1, frame);
    auto bad = parse_trc(text, "frame.trc");
    EXPECT_REFUSED(bad, "frame.trc:7", "Frame#");
  }
  // One wide label row over many short rows: the dense trial would be rows x labels samples
  // (the square of the file's size); either refused or held within 4 samples per byte.
  TempDir dir("trc");
  std::string wide = trc_header("2000", "2000") + "Frame#\tTime";
  for (int m = 0; m < 2000; ++m) wide += "\tM" + std::to_string(m) + "\t\t";
  wide += "\n";
  for (int f = 1; f <= 2000; ++f) {
    wide += std::to_string(f) + "\t" + std::to_string(f * 0.01) + "\n";
  }
  const std::string path = dir / "wide.trc";
  write_file(path, wide);
  auto read = read_trc(path);
  if (read.ok()) {
    EXPECT_LE(read->trial.positions.size(), 4 * wide.size());
  } else {
    EXPECT_NE(read.message().find(path), std::string::npos) << read.message();
  }
}

// --- frames.csv --------------------------------------------------------------------------------

TEST(HostileInput, FrameIndexMustFitUint32) {
  TempDir dir("frames");
  const std::string path = dir / "frames.csv";
  for (const char* index : {"3e33", "1e10", "4294967296", "-1", "1.5", "nan"}) {
    write_file(path, std::string("frame,t,file\n") + index + ",0.5,a.png\n");
    auto frames = read_frames_csv(path);
    EXPECT_REFUSED(frames, path + ":2", "field 'frame'");
  }
  write_file(path, "frame,t,file\n4294967295,0.5,a.png\n");
  auto frames = read_frames_csv(path);
  ASSERT_TRUE(frames.ok()) << frames.message();
  EXPECT_EQ(frames->at(0).index, 4294967295u);
}

// --- Calibration YAML --------------------------------------------------------------------------

std::string calibration_text(const std::string& k_rows, const std::string& d_rows) {
  return "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
         "camera_matrix: !!opencv-matrix\n   rows: " +
         k_rows +
         "\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
         "distortion_coefficients: !!opencv-matrix\n   rows: " +
         d_rows + "\n   cols: 1\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
}

TEST(HostileInput, CalibrationIsCheckedBeforeOpenCvParsesIt) {
  TempDir dir("calibration");
  const std::string good = dir / "good.yaml";
  write_file(good, calibration_text("3", "5"));
  auto calibration = read_calibration(good);
  ASSERT_TRUE(calibration.ok()) << calibration.message();
  EXPECT_EQ(calibration->camera.fx, 500.0);
  // NUL bytes (they hang cv::FileStorage for a minute).
  const std::string nul = dir / "nul.yaml";
  write_file(nul, "%YAML:1.0\n---\nimage_width: 640\n" + std::string(40, '\0') + "\n");
  EXPECT_REFUSED(read_calibration(nul), nul, "NUL");
  // Dimensions a key cannot hold: refused by key before cv::read allocates them.
  const std::string rows = dir / "rows.yaml";
  write_file(rows, calibration_text("100000", "5"));
  EXPECT_REFUSED(read_calibration(rows), rows, "'camera_matrix'");
  write_file(rows, calibration_text("3", "100000"));
  EXPECT_REFUSED(read_calibration(rows), rows, "'distortion_coefficients'");
  write_file(rows, calibration_text("3", "-5"));
  EXPECT_REFUSED(read_calibration(rows), rows, "'distortion_coefficients'");
  // Data that does not fill the matrix it claims.
  std::string short_data = calibration_text("3", "5");
  short_data.replace(short_data.find("0., 0., 1. ]"), 12, "0. ]");
  write_file(rows, short_data);
  EXPECT_REFUSED(read_calibration(rows), rows, "'camera_matrix'");
  // A size that is not an integer.
  std::string real_width = calibration_text("3", "5");
  real_width.replace(real_width.find("640"), 3, "1e30");
  write_file(rows, real_width);
  EXPECT_REFUSED(read_calibration(rows), rows, "'image_width'");
  // Text on which cv::FileStorage loops for ever (found by fuzz_calibration; the input is kept in
  // tests/fuzz/regressions/): refused by the YAML check before OpenCV sees it.
  write_file(rows,
             "%YAML:1.0\n---aaaaaaaaidth: 177\nht:-422\nfla_int'22\nfla_interslcale: 1000.\n");
  EXPECT_REFUSED(read_calibration(rows), rows, "not a calibration file");
}

// --- Colour classes ----------------------------------------------------------------------------

TEST(HostileInput, ColourClassesOfTheWrongShape) {
  TempDir dir("classes");
  const std::string path = dir / "classes.yaml";
  for (const char* text : {"just a scalar\n", "[1, 2, 3]\n", "classes: [1, 2]\n",
                           "classes:\n  - {name: a, y: [0, 9], u: x, v: [0, 9]}\n", ""}) {
    write_file(path, text);
    EXPECT_REFUSED(read_colour_classes(path), path, "colour classes");
  }
}

// --- Images ------------------------------------------------------------------------------------

TEST(HostileInput, ImagesAreDecodedOnlyInTheFormatsExpected) {
  TempDir dir("images");
  // DICOM: 128 bytes of preamble, then "DICM" (cv::imread hands it to GDCM).
  std::string dicom(128, '\0');
  dicom += "DICM";
  dicom += std::string(21, '\0');
  const std::string path = dir / "frame.png";
  write_file(path, dicom);
  EXPECT_REFUSED(read_image_rgb8(path), path, "not a PNG, JPEG or PNM image");
  EXPECT_REFUSED(read_depth_png16(path, 1000), path, "not a PNG image");
  EXPECT_REFUSED(read_depth_tiff(path), path, "not a TIFF image");
  write_file(dir / "map.yaml", "image: frame.png\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_REFUSED(read_occupancy_map(dir / "map.yaml"), path, "not a PNG or PNM image");
  write_file(dir / "height.yaml", "image: frame.png\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_REFUSED(read_height_map(dir / "height.yaml"), path, "not a TIFF image");

  // A PNG whose header claims 100000 x 100000 pixels: refused before a decoder allocates them.
  auto be32 = [](std::uint32_t v) {
    return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                       static_cast<char>(v >> 8), static_cast<char>(v)};
  };
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + "IHDR" + be32(100000) +
                          be32(100000) + std::string("\x08\x02\0\0\0", 5) + be32(0);
  const std::string big = dir / "big.png";
  write_file(big, png);
  EXPECT_REFUSED(read_image_rgb8(big), big, "100000x100000 pixels");

  // map_server's negate is 0 or 1, not anything that fails to parse.
  write_file(dir / "negate.yaml",
             "image: frame.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: abc\n");
  EXPECT_REFUSED(read_occupancy_map(dir / "negate.yaml"), dir / "negate.yaml", "'negate'");
}

// --- PLY ---------------------------------------------------------------------------------------

TEST(HostileInput, PlyVertexCountIsCheckedWithoutOverflow) {
  TempDir dir("ply");
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex COUNT\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  const std::string path = dir / "points.ply";
  // 2^62 + 1 vertices: times 12 wraps to 12, the bytes that follow.
  for (const char* count : {"4611686018427387905", "-1", "many"}) {
    std::string text = header;
    text.replace(text.find("COUNT"), 5, count);
    write_file(path, text + std::string(12, '\0'));
    auto points = read_ply_points(path);
    EXPECT_REFUSED(points, path, "count");
  }
}

// --- Paths that are not regular files ---------------------------------------------------------

TEST(HostileInput, ADirectoryGivenAsAFile) {
  TempDir dir("directories");
  const std::string what = "not a regular file";
  for (const char* name : {"x.trc", "x.c3d", "x.csv", "x.yaml", "x.png", "x.tiff", "x.ply"}) {
    fs::create_directories(dir.path / name);
  }
  EXPECT_REFUSED(read_trc(dir / "x.trc"), dir / "x.trc", what);
  EXPECT_REFUSED(read_c3d(dir / "x.c3d"), dir / "x.c3d", what);
  EXPECT_REFUSED(read_mocap(dir / "x.c3d"), dir / "x.c3d", what);
  EXPECT_REFUSED(read_frames_csv(dir / "x.csv"), dir / "x.csv", what);
  EXPECT_REFUSED(read_robot_csv(dir / "x.csv"), dir / "x.csv", what);
  EXPECT_REFUSED(read_tum_trajectory(dir / "x.csv"), dir / "x.csv", what);
  EXPECT_REFUSED(read_tum_list(dir / "x.csv"), dir / "x.csv", what);
  EXPECT_REFUSED(read_sensors(dir / "x.yaml"), dir / "x.yaml", what);
  EXPECT_REFUSED(read_bodies(dir / "x.yaml"), dir / "x.yaml", what);
  EXPECT_REFUSED(read_calibration(dir / "x.yaml"), dir / "x.yaml", what);
  EXPECT_REFUSED(read_colour_classes(dir / "x.yaml"), dir / "x.yaml", what);
  EXPECT_REFUSED(read_occupancy_map(dir / "x.yaml"), dir / "x.yaml", what);
  EXPECT_REFUSED(read_height_map(dir / "x.yaml"), dir / "x.yaml", what);
  EXPECT_REFUSED(load_robot(dir / "x.yaml"), dir / "x.yaml", what);
  EXPECT_REFUSED(read_image_rgb8(dir / "x.png"), dir / "x.png", what);
  EXPECT_REFUSED(read_depth_png16(dir / "x.png", 1000), dir / "x.png", what);
  EXPECT_REFUSED(read_depth_tiff(dir / "x.tiff"), dir / "x.tiff", what);
  EXPECT_REFUSED(read_ply_points(dir / "x.ply"), dir / "x.ply", what);
  // A map whose image is a directory, and a recording whose sensors.yaml is one.
  write_file(dir / "map.yaml", "image: x.png\nresolution: 0.1\norigin: [0, 0, 0]\n");
  EXPECT_REFUSED(read_occupancy_map(dir / "map.yaml"), dir / "x.png", what);
  fs::create_directories(dir.path / "recording" / "sensors.yaml");
  EXPECT_REFUSED(open_recording(dir / "recording"), dir / "recording/sensors.yaml", what);
}

// --- The shared checks -------------------------------------------------------------------------

TEST(HostileInput, CheckedConversionsAndProducts) {
  EXPECT_EQ(integer_in_range<std::uint32_t>(4294967295.0), 4294967295u);
  EXPECT_FALSE(integer_in_range<std::uint32_t>(4294967296.0));
  EXPECT_FALSE(integer_in_range<std::uint32_t>(-1.0));
  EXPECT_FALSE(integer_in_range<std::uint32_t>(1.5));
  EXPECT_FALSE(integer_in_range<std::uint32_t>(std::nan("")));
  EXPECT_FALSE(integer_in_range<std::int32_t>(std::numeric_limits<double>::infinity()));
  EXPECT_EQ(integer_in_range<std::int64_t>(-9223372036854775808.0),
            std::numeric_limits<std::int64_t>::min());
  EXPECT_FALSE(integer_in_range<std::int64_t>(9223372036854775808.0));
  EXPECT_EQ(integer_in_range<std::uint16_t>(65535.0), 65535u);
  EXPECT_FALSE(integer_in_range<std::uint16_t>(65536.0));
  EXPECT_EQ(checked_mul(std::size_t{1} << 31, std::size_t{1} << 31), std::size_t{1} << 62);
  EXPECT_FALSE(checked_mul(std::size_t{1} << 62, 12));
  EXPECT_FALSE(checked_add(std::numeric_limits<std::size_t>::max(), 1));
}

}  // namespace
}  // namespace stepmap
