// Bad input, end to end on the binary, for the commands that had no such test: warp-demo,
// calibrate camera|extrinsics|tof, mocap convert and segment learn, and runs that exit 3. Each
// case checks the exit code, that standard error names the bad thing, that standard output is
// empty, and what is left on disk: no output, no `*.partial-*` temporary, earlier files as they
// were. None needs a Vulkan device (warp-demo's exit 3 is the same without one).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cli.h"
#include "stepmap/core/depth_image.h"
#include "temp_dir.h"
#include "test_data.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::run_stepmap_split;
using test::TempDir;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string q(const std::string& path) {
  return "'" + path + "'";
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Whether a write under `dir` left its temporary (core/atomic_file.h: STEM.partial-PID.EXT).
bool temporary_left(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (has(e.path().filename().string(), ".partial-")) return true;
  }
  return false;
}

// A refusal: `code`, standard error holding `says`, nothing on standard output.
void expect_refused(const std::string& args, int code, const std::string& says) {
  SCOPED_TRACE(args);
  const CliRun run = run_stepmap_split(args);
  EXPECT_EQ(run.code, code) << run.err;
  EXPECT_TRUE(has(run.err, says)) << run.err;
  EXPECT_EQ(run.out, "");
}

std::string chessboards() {
  return test::test_data_path("calibration/opencv-chessboard-9x6").string();
}

// ---- warp-demo (it reads no file: its inputs are options and the output folder)

TEST(CliBadInput, WarpDemoRefusesBadOptionsBeforeMakingItsFolder) {
  TempDir dir("bad_warp_options");
  const std::string out = " --out " + q(dir / "demo");
  expect_refused("warp-demo --grid 1,2,3" + out, 2, "--grid");
  expect_refused("warp-demo --grid -2,-2,4,4,nan" + out, 2, "grid resolution");
  expect_refused("warp-demo --backend cuda" + out, 2, "'cuda'");
  expect_refused("warp-demo --frames 0" + out, 2, "--frames");
  expect_refused("warp-demo --frames many" + out, 2, "--frames");
  EXPECT_FALSE(fs::exists(dir / "demo"));
}

TEST(CliBadInput, WarpDemoRefusesAnOutputFolderUnderAFile) {
  TempDir dir("bad_warp_out");
  write_text(dir / "file", "earlier");
  // Found before the work, so a usage error (2), not an environment one.
  expect_refused("warp-demo --backend reference --frames 1 --out " + q(dir / "file/demo"), 2,
                 dir / "file/demo");
  EXPECT_EQ(read_text(dir / "file"), "earlier");
}

TEST(CliBadInput, WarpDemoWithoutItsDeviceExitsThreeAndLeavesNoFolder) {
  TempDir dir("bad_warp_device");
  // No device matches (or there is none at all): the environment, 3.
  expect_refused("warp-demo --device no-such-gpu --frames 1 --out " + q(dir / "demo"), 3, "Vulkan");
  EXPECT_FALSE(fs::exists(dir / "demo")) << "the probe of the folder must not leave it";
}

// ---- calibrate camera

TEST(CliBadInput, CalibrateCameraNamesAMissingImagesFolder) {
  TempDir dir("bad_camera_missing");
  write_text(dir / "notes.txt", "not a folder");
  for (const std::string& images : {dir / "nowhere", dir / "notes.txt"}) {
    expect_refused("calibrate camera --images " + q(images) + " --out " + q(dir / "c.yaml"), 2,
                   images + ": not a folder");
  }
  EXPECT_FALSE(fs::exists(dir / "c.yaml"));
}

TEST(CliBadInput, CalibrateCameraRefusesAFolderWithoutImages) {
  // Nothing to read is bad input (2), not a calibration that failed (1).
  TempDir dir("bad_camera_no_images");
  fs::create_directories(dir / "empty");
  expect_refused("calibrate camera --images " + q(dir / "empty") + " --out " + q(dir / "c.yaml"), 2,
                 dir / "empty");
  fs::create_directories(dir / "text");
  write_text(dir / "text/view.png", "hello, not a PNG");
  expect_refused("calibrate camera --images " + q(dir / "text") + " --out " + q(dir / "c.yaml"), 2,
                 "view.png");
  EXPECT_FALSE(fs::exists(dir / "c.yaml"));
}

TEST(CliBadInput, CalibrateCameraWithoutTheBoardInViewIsNotMet) {
  // Readable images that do not show an 11x8 board: the calibration fails on valid input (1).
  TempDir dir("bad_camera_no_board");
  fs::create_directories(dir / "one");
  fs::copy_file(chessboards() + "/left01.jpg", dir / "one/left01.jpg");
  expect_refused(
      "calibrate camera --board 11x8 --images " + q(dir / "one") + " --out " + q(dir / "c.yaml"), 1,
      "no 11x8 chessboard");
  EXPECT_FALSE(fs::exists(dir / "c.yaml"));
}

TEST(CliBadInput, CalibrateCameraRefusesABadBoardOrSquare) {
  TempDir dir("bad_camera_options");
  const std::string args =
      "calibrate camera --images " + q(chessboards()) + " --out " + q(dir / "c.yaml");
  expect_refused(args + " --square -1", 2, "--square");
  expect_refused(args + " --square nan", 2, "--square");
  expect_refused(args + " --board 9by6", 2, "'9by6'");
  EXPECT_FALSE(fs::exists(dir / "c.yaml"));
}

TEST(CliBadInput, CalibrateCameraThatCannotWriteExitsThree) {
  // The calibration succeeds; only its file cannot be written (its figures are on stdout).
  TempDir dir("bad_camera_write");
  write_text(dir / "file", "earlier");
  const CliRun run = run_stepmap_split("calibrate camera --images " + q(chessboards()) + " --out " +
                                       q(dir / "file/c.yaml"));
  EXPECT_EQ(run.code, 3) << run.err;
  EXPECT_TRUE(has(run.err, dir / "file/c.yaml")) << run.err;
  EXPECT_EQ(read_text(dir / "file"), "earlier");
}

// ---- calibrate extrinsics

// A recording that opens: one camera on a three-marker head body, two mocap frames, one image.
void write_recording(const fs::path& root) {
  fs::create_directories(root / "head_camera");
  write_text(root / "sensors.yaml",
             "sensors:\n"
             "  - {name: head_camera, kind: camera, calibration: head_camera.yaml, body: head}\n");
  write_text(root / "bodies.yaml",
             "bodies:\n"
             "  - name: head\n"
             "    markers:\n"
             "      - {label: h1, position: [0.27, 0.04, 0.02]}\n"
             "      - {label: h2, position: [-0.14, 0.25, 0.05]}\n"
             "      - {label: h3, position: [-0.17, -0.21, 0.09]}\n");
  const std::string header =
      "PathFileType\t4\t(X/Y/Z)\tmocap.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
      "100\t100\t2\t3\tm\n"
      "Frame#\tTime\th1\t\t\th2\t\t\th3\t\t\n"
      "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n";
  const std::string markers = "\t0.27\t0.04\t0.02\t-0.14\t0.25\t0.05\t-0.17\t-0.21\t0.09\n";
  write_text(root / "mocap.trc", header + "1\t0" + markers + "2\t0.01" + markers);
  write_text(root / "head_camera/frames.csv", "frame,t,file\n0,0.005,000000.jpg\n");
  fs::copy_file(chessboards() + "/left01.jpg", root / "head_camera/000000.jpg");
  fs::copy_file(chessboards() + "/left_intrinsics.yml", root / "head_camera.yaml");
}

TEST(CliBadInput, CalibrateExtrinsicsNamesAMissingRecording) {
  TempDir dir("bad_extrinsics_missing");
  expect_refused("calibrate extrinsics --sensor head_camera --recording " + q(dir / "nowhere") +
                     " --out " + q(dir / "bodies.yaml"),
                 2, dir / "nowhere");
  EXPECT_FALSE(fs::exists(dir / "bodies.yaml"));
}

TEST(CliBadInput, CalibrateExtrinsicsRefusesBrokenRecordingFiles) {
  TempDir dir("bad_extrinsics_files");
  const fs::path rec = dir.path / "rec";
  write_recording(rec);
  const std::string bodies = read_text((rec / "bodies.yaml").string());
  const std::string args = "calibrate extrinsics --sensor head_camera --recording " + q(rec);
  // The default output is the recording's own bodies.yaml: it must stay as it was.
  write_text((rec / "head_camera.yaml").string(), "hello, not a calibration");
  expect_refused(args, 2, (rec / "head_camera.yaml").string());
  write_text((rec / "sensors.yaml").string(), "sensors: [oops\n");
  expect_refused(args, 2, (rec / "sensors.yaml").string());
  EXPECT_EQ(read_text((rec / "bodies.yaml").string()), bodies);
  EXPECT_FALSE(temporary_left(rec));
}

TEST(CliBadInput, CalibrateExtrinsicsRefusesBadOptions) {
  TempDir dir("bad_extrinsics_options");
  const fs::path rec = dir.path / "rec";
  write_recording(rec);
  const std::string bodies = read_text((rec / "bodies.yaml").string());
  const std::string args = "calibrate extrinsics --recording " + q(rec) + " --sensor ";
  expect_refused(args + "nobody", 2, "'nobody'");
  expect_refused(args + "head_camera --offset nan", 2, "--offset");
  expect_refused(args + "head_camera --square 0", 2, "--square");
  expect_refused(args + "head_camera --board 9x1", 2, "'9x1'");
  EXPECT_EQ(read_text((rec / "bodies.yaml").string()), bodies);
  EXPECT_FALSE(temporary_left(rec));
}

// ---- calibrate tof

// An 8x6 calibration without distortion.
const char* const kSmallCalibration =
    "%YAML:1.0\n---\nimage_width: 8\nimage_height: 6\n"
    "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
    "   data: [ 10., 0., 4., 0., 10., 3., 0., 0., 1. ]\n"
    "distortion_coefficients: !!opencv-matrix\n   rows: 5\n   cols: 1\n   dt: d\n"
    "   data: [ 0., 0., 0., 0., 0. ]\n";

// `frames` under `dir`, as `calibrate tof --frames` reads them: frames.csv and a range TIFF
// each, a wall at 1 m.
void write_wall(const fs::path& dir, int frames) {
  fs::create_directories(dir);
  std::string csv = "frame,t,range\n";
  for (int k = 0; k < frames; ++k) {
    const std::string name = std::to_string(k) + ".tiff";
    DepthImage range(8, 6);
    range.metres.assign(range.metres.size(), 1.0f);
    ASSERT_TRUE(write_depth_tiff((dir / name).string(), range).ok());
    csv += std::to_string(k) + "," + std::to_string(k / 15.0) + "," + name + "\n";
  }
  write_text((dir / "frames.csv").string(), csv);
}

// What calibrate tof writes for --out DIR/t.yaml: the calibration and the mask beside it.
void expect_no_tof_output(const TempDir& dir) {
  EXPECT_FALSE(fs::exists(dir / "t.yaml"));
  EXPECT_FALSE(fs::exists(dir / "t_offsets.tiff"));
  EXPECT_FALSE(temporary_left(dir.path));
}

TEST(CliBadInput, CalibrateTofNamesMissingInputs) {
  TempDir dir("bad_tof_missing");
  write_text(dir / "tof.yaml", kSmallCalibration);
  ASSERT_NO_FATAL_FAILURE(write_wall(dir.path / "wall", 2));
  const std::string out = " --wall-distance 1 --out " + q(dir / "t.yaml");
  expect_refused(
      "calibrate tof --calib " + q(dir / "tof.yaml") + " --frames " + q(dir / "nowhere") + out, 2,
      dir / "nowhere/frames.csv");
  expect_refused(
      "calibrate tof --calib " + q(dir / "none.yaml") + " --frames " + q(dir / "wall") + out, 2,
      dir / "none.yaml");
  expect_no_tof_output(dir);
}

TEST(CliBadInput, CalibrateTofRefusesMalformedInputs) {
  TempDir dir("bad_tof_malformed");
  write_text(dir / "tof.yaml", kSmallCalibration);
  write_text(dir / "text.yaml", "hello, not a calibration");
  ASSERT_NO_FATAL_FAILURE(write_wall(dir.path / "wall", 2));
  fs::create_directories(dir / "no_files");
  write_text(dir / "no_files/frames.csv", "frame,t\n0,0.0\n");
  fs::create_directories(dir / "bad_index");
  write_text(dir / "bad_index/frames.csv", "frame,t,range\nzero,0.0,0.tiff\n");
  const std::string out = " --wall-distance 1 --out " + q(dir / "t.yaml");
  const std::string calib = "calibrate tof --calib " + q(dir / "tof.yaml") + " --frames ";
  expect_refused(
      "calibrate tof --calib " + q(dir / "text.yaml") + " --frames " + q(dir / "wall") + out, 2,
      dir / "text.yaml");
  expect_refused(calib + q(dir / "no_files") + out, 2, dir / "no_files/frames.csv");
  expect_refused(calib + q(dir / "bad_index") + out, 2, dir / "bad_index/frames.csv:2");
  expect_no_tof_output(dir);
}

TEST(CliBadInput, CalibrateTofWithNoReadableFrameIsBadInput) {
  // Every range file is text: nothing was read, so bad input (2), as `map camera` does when
  // every frame is skipped.
  TempDir dir("bad_tof_text_frames");
  write_text(dir / "tof.yaml", kSmallCalibration);
  fs::create_directories(dir / "wall");
  write_text(dir / "wall/frames.csv", "frame,t,range\n0,0.0,0.tiff\n1,0.1,1.tiff\n");
  write_text(dir / "wall/0.tiff", "hello");
  write_text(dir / "wall/1.tiff", "hello");
  expect_refused("calibrate tof --calib " + q(dir / "tof.yaml") + " --frames " + q(dir / "wall") +
                     " --wall-distance 1 --out " + q(dir / "t.yaml"),
                 2, "0.tiff");
  expect_no_tof_output(dir);
}

TEST(CliBadInput, CalibrateTofRefusesBadNumbers) {
  TempDir dir("bad_tof_numbers");
  write_text(dir / "tof.yaml", kSmallCalibration);
  ASSERT_NO_FATAL_FAILURE(write_wall(dir.path / "wall", 2));
  const std::string args = "calibrate tof --calib " + q(dir / "tof.yaml") + " --frames " +
                           q(dir / "wall") + " --out " + q(dir / "t.yaml");
  expect_refused(args + " --wall-distance -1", 2, "--wall-distance");
  expect_refused(args + " --wall-distance nan", 2, "--wall-distance");
  expect_refused(args + " --wall-distance 1 --interval inf", 2, "--interval");
  expect_no_tof_output(dir);
}

TEST(CliBadInput, CalibrateTofLeavesNoMaskWhenItsCalibrationCannotBeWritten) {
  // The mask is written first; when the calibration then fails, the mask must not stay beside
  // it (an earlier t.yaml would name a mask it was not made with).
  TempDir dir("bad_tof_write");
  write_text(dir / "tof.yaml", kSmallCalibration);
  ASSERT_NO_FATAL_FAILURE(write_wall(dir.path / "wall", 12));
  fs::create_directories(dir / "t.yaml");  // a folder where the calibration goes
  const CliRun run =
      run_stepmap_split("calibrate tof --calib " + q(dir / "tof.yaml") + " --frames " +
                        q(dir / "wall") + " --wall-distance 1 --out " + q(dir / "t.yaml"));
  EXPECT_EQ(run.code, 3) << run.err;
  EXPECT_TRUE(has(run.err, dir / "t.yaml")) << run.err;
  EXPECT_EQ(run.out, "");
  EXPECT_TRUE(fs::is_directory(dir / "t.yaml"));
  EXPECT_FALSE(fs::exists(dir / "t_offsets.tiff"));
  EXPECT_FALSE(temporary_left(dir.path));
}

// ---- mocap convert

TEST(CliBadInput, MocapConvertNamesAMissingInputAndKeepsAnEarlierOutput) {
  TempDir dir("bad_mocap_missing");
  write_text(dir / "out.c3d", "earlier");
  expect_refused("mocap convert " + q(dir / "nowhere.trc") + " " + q(dir / "out.c3d"), 2,
                 dir / "nowhere.trc");
  EXPECT_EQ(read_text(dir / "out.c3d"), "earlier");
  EXPECT_FALSE(temporary_left(dir.path));
}

TEST(CliBadInput, MocapConvertRefusesMalformedFiles) {
  TempDir dir("bad_mocap_malformed");
  write_text(dir / "text.trc", "hello\n");
  write_text(dir / "text.c3d", "hello\n");
  write_text(dir / "short.trc", "PathFileType\t4\t(X/Y/Z)\tshort.trc\nDataRate\tCameraRate\n");
  const std::string out = " " + q(dir / "out.trc");
  expect_refused("mocap convert " + q(dir / "text.trc") + " " + q(dir / "out.c3d"), 2,
                 dir / "text.trc: not a TRC file");
  expect_refused("mocap convert " + q(dir / "text.c3d") + out, 2, dir / "text.c3d: truncated");
  expect_refused("mocap convert " + q(dir / "short.trc") + " " + q(dir / "out.c3d"), 2,
                 dir / "short.trc: truncated TRC header");
  EXPECT_FALSE(fs::exists(dir / "out.trc"));
  EXPECT_FALSE(fs::exists(dir / "out.c3d"));
  EXPECT_FALSE(temporary_left(dir.path));
}

TEST(CliBadInput, MocapConvertRefusesAnUnknownOutputFormat) {
  TempDir dir("bad_mocap_format");
  STEPMAP_REQUIRE_TEST_FILE(trc, "mocap/opensim/test_walking.trc");
  expect_refused("mocap convert " + q(trc.string()) + " " + q(dir / "out.csv"), 2,
                 dir / "out.csv: unknown motion-capture format");
  EXPECT_FALSE(fs::exists(dir / "out.csv"));
}

// ---- segment learn

TEST(CliBadInput, SegmentLearnNamesAMissingImageOrMask) {
  TempDir dir("bad_learn_missing");
  const std::string image = chessboards() + "/left01.jpg", out = " --out " + q(dir / "c.yaml");
  expect_refused("segment learn --sample " + q(dir / "nowhere.png:" + image + ":floor") + out, 2,
                 dir / "nowhere.png");
  expect_refused("segment learn --sample " + q(image + ":" + dir / "nowhere.png:floor") + out, 2,
                 dir / "nowhere.png");
  EXPECT_FALSE(fs::exists(dir / "c.yaml"));
}

TEST(CliBadInput, SegmentLearnRefusesAMalformedSample) {
  TempDir dir("bad_learn_malformed");
  write_text(dir / "text.png", "hello, not a PNG");
  STEPMAP_REQUIRE_TEST_FILE(map, "maps/willow-garage/willow-full.pgm");
  const std::string image = chessboards() + "/left01.jpg", out = " --out " + q(dir / "c.yaml");
  const std::string learn = "segment learn --sample ";
  expect_refused(learn + q(image) + out, 2, "is not IMAGE:MASK:NAME");
  expect_refused(learn + q(image + ":floor") + out, 2, "is not IMAGE:MASK:NAME");
  expect_refused(learn + q(dir / "text.png:" + image + ":floor") + out, 2, dir / "text.png");
  expect_refused(learn + q(image + ":" + dir / "text.png:floor") + out, 2, dir / "text.png");
  expect_refused(learn + q(image + ":" + map.string() + ":floor") + out, 2,
                 map.string() + " is 584x526");
  EXPECT_FALSE(fs::exists(dir / "c.yaml"));
}

TEST(CliBadInput, SegmentLearnRefusesAnEmptyClassName) {
  // `IMAGE:MASK:` names no class; a nameless class cannot be asked for later (--class).
  TempDir dir("bad_learn_name");
  const std::string image = chessboards() + "/left01.jpg";
  expect_refused(
      "segment learn --sample " + q(image + ":" + image + ":") + " --out " + q(dir / "c.yaml"), 2,
      "--sample");
  EXPECT_FALSE(fs::exists(dir / "c.yaml"));
}

TEST(CliBadInput, SegmentLearnRefusesBadNumbers) {
  TempDir dir("bad_learn_numbers");
  const std::string image = chessboards() + "/left01.jpg";
  const std::string args =
      "segment learn --sample " + q(image + ":" + image + ":floor") + " --out " + q(dir / "c.yaml");
  expect_refused(args + " --trim 0.9", 2, "--trim");
  expect_refused(args + " --trim nan", 2, "--trim");
  expect_refused(args + " --margin 300", 2, "--margin");
  expect_refused(args + " --margin -1", 2, "--margin");
  EXPECT_FALSE(fs::exists(dir / "c.yaml"));
}

// ---- exit 3: an output that cannot be written once the work is done

TEST(CliBadInput, AnOutputUnderARegularFileExitsThree) {
  // FILE/out is ENOTDIR for everyone, root included (a read-only folder is not, for root).
  TempDir dir("bad_output_enotdir");
  STEPMAP_REQUIRE_TEST_FILE(trc, "mocap/opensim/test_walking.trc");
  write_text(dir / "file", "earlier");
  const std::string image = chessboards() + "/left01.jpg";
  for (const std::string& args :
       {"mocap convert " + q(trc.string()) + " " + q(dir / "file/out.c3d"),
        "segment learn --sample " + q(image + ":" + image + ":floor") + " --out " +
            q(dir / "file/out.yaml")}) {
    SCOPED_TRACE(args);
    const CliRun run = run_stepmap_split(args);
    EXPECT_EQ(run.code, 3) << run.err;
    EXPECT_TRUE(has(run.err, dir / "file/out.")) << run.err;
  }
  EXPECT_EQ(read_text(dir / "file"), "earlier");
  EXPECT_FALSE(temporary_left(dir.path));
}

TEST(CliBadInput, AnOutputThatIsAFolderExitsThreeAndTheFolderStays) {
  TempDir dir("bad_output_folder");
  STEPMAP_REQUIRE_TEST_FILE(c3d, "mocap/motion-analysis/Res16bits.c3d");
  fs::create_directories(dir / "out.trc");
  expect_refused("mocap convert " + q(c3d.string()) + " " + q(dir / "out.trc"), 3, dir / "out.trc");
  EXPECT_TRUE(fs::is_directory(dir / "out.trc"));
  EXPECT_FALSE(temporary_left(dir.path));
}

}  // namespace
}  // namespace stepmap
