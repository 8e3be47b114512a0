// Motion-capture files: the real TRC/C3D pairs of tests/data agree, every C3D encoding
// (Intel, DEC, MIPS; float and scaled integer) decodes hand-built bytes and round-trips, and
// damaged files are refused with the file, frame and field named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "stepmap/core/mocap.h"
#include "stepmap/tests/prng.h"
#include "stepmap/tests/test_data.h"

namespace stepmap {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void expect_pair_agrees(const std::string& trc_path, const std::string& c3d_path,
                        double tolerance_m, std::size_t expected_missing) {
  auto trc = read_trc(trc_path);
  ASSERT_TRUE(trc.ok()) << trc.message();
  auto c3d = read_c3d(c3d_path);
  ASSERT_TRUE(c3d.ok()) << c3d.message();
  const MocapTrial& a = trc->trial;
  const MocapTrial& b = c3d->trial;
  ASSERT_EQ(a.frame_count(), b.frame_count());
  ASSERT_EQ(a.marker_count(), b.marker_count());
  EXPECT_EQ(a.rate_hz, b.rate_hz);
  EXPECT_EQ(a.first_frame, b.first_frame);
  std::size_t missing = 0;
  double worst = 0;
  for (std::size_t f = 0; f < a.frame_count(); ++f) {
    EXPECT_NEAR(a.times[f], b.times[f], 1e-9) << "frame " << f;
    // Markers by index: Res16bits.c3d keeps only 4-character labels.
    for (std::size_t m = 0; m < a.marker_count(); ++m) {
      const bool seen = marker_seen(a.at(f, m));
      ASSERT_EQ(seen, marker_seen(b.at(f, m))) << "frame " << f << " marker " << a.labels[m];
      if (!seen) {
        ++missing;
        continue;
      }
      worst = std::max(worst, (a.at(f, m) - b.at(f, m)).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LE(worst, tolerance_m);
  EXPECT_EQ(missing, expected_missing);
}

TEST(Mocap, RealMotionAnalysisPairAgrees) {
  STEPMAP_REQUIRE_TEST_FILE(trc, "mocap/motion-analysis/Res16bits.trc");
  STEPMAP_REQUIRE_TEST_FILE(c3d, "mocap/motion-analysis/Res16bits.c3d");
  // The TRC prints 5 decimals of millimetres: agreement to half of the last digit (5e-9 m).
  // 15 empty fields in the data rows: 5 unseen marker samples (the PROVENANCE's "115 empty cells"
  // does not match the file).
  expect_pair_agrees(trc, c3d, 5.0e-9 + 1e-15, 5);  // + the mm -> m rounding
  auto file = read_trc(trc);
  ASSERT_TRUE(file.ok());
  EXPECT_EQ(file->trial.labels[0], "R.TETE");
  EXPECT_EQ(file->units, "mm");
  std::size_t missing = 0;
  for (const MarkerGaps& g : marker_gaps(file->trial)) missing += g.missing_frames;
  EXPECT_EQ(missing, 5u);
}

TEST(Mocap, RealOpenSimPairAgrees) {
  STEPMAP_REQUIRE_TEST_FILE(trc, "mocap/opensim/test_walking.trc");
  STEPMAP_REQUIRE_TEST_FILE(c3d, "mocap/opensim/test_walking.c3d");
  // 16 significant digits of millimetres: below 1e-12 m. Unseen markers are 0, 0, 0 in the TRC
  // and flagged by a negative residual in the C3D; both read as unseen.
  auto file = read_trc(trc);
  ASSERT_TRUE(file.ok()) << file.message();
  std::size_t missing = 0;
  for (const MarkerGaps& g : marker_gaps(file->trial)) missing += g.missing_frames;
  EXPECT_GT(missing, 0u);
  expect_pair_agrees(trc, c3d, 1e-12, missing);
  EXPECT_EQ(file->trial.frame_count(), 806u);
  EXPECT_EQ(file->trial.rate_hz, 250.0);
}

MocapTrial random_trial(test::Prng& rng, std::size_t frames, std::size_t markers) {
  MocapTrial t;
  t.rate_hz = 240;
  t.first_frame = 7;
  for (std::size_t m = 0; m < markers; ++m) t.labels.push_back("head_" + std::to_string(m));
  for (std::size_t f = 0; f < frames; ++f) {
    t.times.push_back((t.first_frame - 1 + static_cast<double>(f)) / t.rate_hz);
    for (std::size_t m = 0; m < markers; ++m) {
      if (rng.uniform() < 0.1) {
        t.positions.emplace_back(kNaN, kNaN, kNaN);
      } else {
        t.positions.emplace_back(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0, 2));
      }
    }
  }
  return t;
}

void expect_same(const MocapTrial& a, const MocapTrial& b, double tolerance) {
  ASSERT_EQ(a.frame_count(), b.frame_count());
  ASSERT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.first_frame, b.first_frame);
  EXPECT_NEAR(a.rate_hz, b.rate_hz, 1e-4);
  for (std::size_t f = 0; f < a.frame_count(); ++f) {
    EXPECT_NEAR(a.times[f], b.times[f], 1e-9);
    for (std::size_t m = 0; m < a.marker_count(); ++m) {
      ASSERT_EQ(marker_seen(a.at(f, m)), marker_seen(b.at(f, m))) << f << " " << m;
      if (marker_seen(a.at(f, m))) {
        ASSERT_LE((a.at(f, m) - b.at(f, m)).cwiseAbs().maxCoeff(), tolerance) << f << " " << m;
      }
    }
  }
}

TEST(Mocap, TrcRoundTrip) {
  test::Prng rng(11);
  const MocapTrial trial = random_trial(rng, 50, 5);
  for (const char* units : {"mm", "m"}) {
    auto back = parse_trc(format_trc(trial, "x.trc", units), "x.trc");
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_TRUE(back->notes.empty()) << back->notes.front();
    expect_same(trial, back->trial, 1e-15);  // shortest round-trip digits; one division
  }
}

TEST(Mocap, C3dRoundTripEveryEncoding) {
  test::Prng rng(12);
  const MocapTrial trial = random_trial(rng, 30, 6);
  for (C3dProcessor processor : {C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kMips}) {
    for (bool float_data : {true, false}) {
      C3dWriteOptions options;
      options.processor = processor;
      options.float_data = float_data;
      options.integer_scale = 0.1;  // mm per count: +-3.2 m range
      auto bytes = encode_c3d(trial, options);
      ASSERT_TRUE(bytes.ok()) << bytes.message();
      auto back = parse_c3d(*bytes, "x.c3d");
      ASSERT_TRUE(back.ok()) << back.message();
      EXPECT_TRUE(back->notes.empty()) << back->notes.front();
      SCOPED_TRACE(testing::Message() << "processor " << static_cast<int>(processor)
                                      << (float_data ? " float" : " integer"));
      // Float: single precision of millimetres (2 m = 2000 mm -> 1.2e-4 mm); integer: half a
      // count (0.05 mm) plus the float scale's own rounding.
      expect_same(trial, back->trial, float_data ? 2.5e-7 : 5.1e-5);
    }
  }
}

// --- Hand-built byte fixtures, independent of the writer ---------------------------------------

struct Fixture {
  std::vector<std::uint8_t> bytes = std::vector<std::uint8_t>(3 * 512, 0);
  bool big = false;
  void u16(std::size_t at, std::uint16_t v) {
    bytes[at + (big ? 1 : 0)] = static_cast<std::uint8_t>(v);
    bytes[at + (big ? 0 : 1)] = static_cast<std::uint8_t>(v >> 8);
  }
  void raw(std::size_t at, std::initializer_list<std::uint8_t> b) {
    std::copy(b.begin(), b.end(), bytes.begin() + static_cast<std::ptrdiff_t>(at));
  }
};

// One marker "A", two frames numbered from 10, at 120 Hz. `scale`, `rate` and the point data
// bytes are given in the target encoding by the caller.
Fixture make_fixture(std::uint8_t processor, bool big, std::initializer_list<std::uint8_t> scale,
                     std::initializer_list<std::uint8_t> rate,
                     std::initializer_list<std::uint8_t> points) {
  Fixture fx;
  fx.big = big;
  fx.bytes[0] = 2;
  fx.bytes[1] = 0x50;
  fx.u16(2, 1);   // points
  fx.u16(4, 0);   // analog
  fx.u16(6, 10);  // first frame
  fx.u16(8, 11);  // last frame
  fx.raw(12, scale);
  fx.u16(16, 3);  // data start block
  fx.raw(20, rate);
  // Parameter block: group POINT (id 1) then LABELS and UNITS.
  std::size_t p = 512;
  fx.raw(p, {1, 0x50, 1, processor});
  p += 4;
  fx.raw(p, {5, static_cast<std::uint8_t>(-1), 'P', 'O', 'I', 'N', 'T'});
  fx.u16(p + 7, 3);
  fx.bytes[p + 9] = 0;
  p += 10;
  fx.raw(p, {6, 1, 'L', 'A', 'B', 'E', 'L', 'S'});
  fx.u16(p + 8, 2 + 2 + 2 + 4 + 1);
  fx.raw(p + 10, {static_cast<std::uint8_t>(-1), 2, 4, 1, 'A', ' ', ' ', ' ', 0});
  p += 10 + 9;
  fx.raw(p, {5, 1, 'U', 'N', 'I', 'T', 'S'});
  fx.u16(p + 7, 0);
  fx.raw(p + 9, {static_cast<std::uint8_t>(-1), 1, 2, 'm', 'm', 0});
  fx.raw(1024, points);
  return fx;
}

TEST(Mocap, C3dDecFloatFixture) {
  // VAX F floats: 1.0 = 80 40 00 00, 2.0 = 00 41 00 00, -1.0 = 80 C0 00 00, 0.75 = 40 40 00 00,
  // 120.0 = F0 43 00 00; scale -1.0. Frame 2's residual is -1 (unseen).
  Fixture fx =
      make_fixture(85, false, {0x80, 0xC0, 0, 0}, {0xF0, 0x43, 0, 0},
                   {0x80, 0x40, 0, 0, 0x00, 0x41, 0, 0, 0x80, 0xC0, 0, 0, 0,    0,    0, 0,
                    0x40, 0x40, 0, 0, 0x40, 0x40, 0, 0, 0x40, 0x40, 0, 0, 0x80, 0xC0, 0, 0});
  auto file = parse_c3d(fx.bytes, "dec.c3d");
  ASSERT_TRUE(file.ok()) << file.message();
  const MocapTrial& t = file->trial;
  ASSERT_EQ(t.frame_count(), 2u);
  EXPECT_EQ(t.first_frame, 10u);
  EXPECT_EQ(t.rate_hz, 120.0);
  EXPECT_EQ(t.labels.at(0), "A");
  EXPECT_NEAR(t.times[0], 9.0 / 120.0, 1e-12);
  EXPECT_EQ(t.at(0, 0), Eigen::Vector3d(0.001, 0.002, -0.001));
  EXPECT_FALSE(marker_seen(t.at(1, 0)));
}

TEST(Mocap, C3dMipsIntegerFixture) {
  // Big-endian: scale 0.5 (3F 00 00 00), rate 120 (42 F0 00 00); integers 100, -20, 7 counts.
  Fixture fx = make_fixture(86, true, {0x3F, 0, 0, 0}, {0x42, 0xF0, 0, 0},
                            {0x00, 100, 0xFF, 0xEC, 0x00, 7, 0x00, 0x00,  //
                             0x00, 1, 0x00, 2, 0x00, 3, 0xFF, 0xFF});
  auto file = parse_c3d(fx.bytes, "mips.c3d");
  ASSERT_TRUE(file.ok()) << file.message();
  const MocapTrial& t = file->trial;
  EXPECT_EQ(t.rate_hz, 120.0);
  EXPECT_EQ(t.at(0, 0), Eigen::Vector3d(0.05, -0.01, 0.0035));
  EXPECT_FALSE(marker_seen(t.at(1, 0)));
}

TEST(Mocap, C3dIntelIntegerFixture) {
  // Little-endian: scale 0.25 (00 00 80 3E), rate 120 (00 00 F0 42).
  Fixture fx = make_fixture(84, false, {0, 0, 0x80, 0x3E}, {0, 0, 0xF0, 0x42},
                            {8, 0, 0xF8, 0xFF, 0, 0, 0x10, 0x00,  //
                             4, 0, 4, 0, 4, 0, 0x00, 0x00});
  auto file = parse_c3d(fx.bytes, "intel.c3d");
  ASSERT_TRUE(file.ok()) << file.message();
  EXPECT_EQ(file->trial.at(0, 0), Eigen::Vector3d(0.002, -0.002, 0.0));
  EXPECT_EQ(file->trial.at(1, 0), Eigen::Vector3d(0.001, 0.001, 0.001));
}

// --- Damaged files --------------------------------------------------------------------------

TEST(Mocap, TruncatedC3dNamesTheFrame) {
  test::Prng rng(3);
  auto bytes = encode_c3d(random_trial(rng, 40, 3));
  ASSERT_TRUE(bytes.ok());
  // Cut inside the data: a header block and one parameter block, then 40 frames of 48 bytes.
  std::vector<std::uint8_t> cut(bytes->begin(), bytes->begin() + 2 * 512 + 20 * 48 + 10);
  auto file = parse_c3d(cut, "cut.c3d");
  ASSERT_FALSE(file.ok());
  EXPECT_NE(file.message().find("cut.c3d"), std::string::npos) << file.message();
  EXPECT_NE(file.message().find("truncated"), std::string::npos) << file.message();
  EXPECT_NE(file.message().find("frame 27"), std::string::npos) << file.message();

  std::vector<std::uint8_t> header_only(bytes->begin(), bytes->begin() + 300);
  EXPECT_FALSE(parse_c3d(header_only, "short.c3d").ok());
  std::vector<std::uint8_t> not_c3d = *bytes;
  not_c3d[1] = 0;
  auto bad = parse_c3d(not_c3d, "bad.c3d");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("not a C3D"), std::string::npos);
  std::vector<std::uint8_t> bad_processor = *bytes;
  bad_processor[512 + 3] = 99;
  EXPECT_FALSE(parse_c3d(bad_processor, "p.c3d").ok());
}

TEST(Mocap, CorruptC3dParametersAreRefusedNotOverrun) {
  test::Prng rng(4);
  auto bytes = encode_c3d(random_trial(rng, 5, 2));
  ASSERT_TRUE(bytes.ok());
  // Random byte damage in the header and parameter section: never a crash or an overrun (ASan
  // watches), either an error or a trial whose sizes are consistent.
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::uint8_t> damaged = *bytes;
    for (int k = 0; k < 4; ++k) damaged[rng.below(1024)] = rng.byte();
    auto file = parse_c3d(damaged, "damaged.c3d");
    if (file.ok()) {
      EXPECT_EQ(file->trial.positions.size(),
                file->trial.frame_count() * file->trial.marker_count());
    }
  }
}

std::string small_trc() {
  return "PathFileType\t4\t(X/Y/Z)\tt.trc\n"
         "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
         "OrigNumFrames\n"
         "100\t100\t3\t2\tmm\t100\t1\t3\n"
         "Frame#\tTime\tA\t\t\tB\t\t\n"
         "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
         "\n"
         "1\t0.00\t1\t2\t3\t4\t5\t6\n"
         "2\t0.01\t1\t2\t3\t\t\t\n"
         "3\t0.02\t1\t2\t3\n";
}

TEST(Mocap, TrcGapsAndShortRows) {
  auto file = parse_trc(small_trc(), "t.trc");
  ASSERT_TRUE(file.ok()) << file.message();
  const MocapTrial& t = file->trial;
  ASSERT_EQ(t.frame_count(), 3u);
  EXPECT_EQ(t.at(0, 1), Eigen::Vector3d(0.004, 0.005, 0.006));
  EXPECT_FALSE(marker_seen(t.at(1, 1)));
  EXPECT_FALSE(marker_seen(t.at(2, 1)));  // a row cut short (with its newline) is a gap
  const auto gaps = marker_gaps(t);
  EXPECT_EQ(gaps[1].missing_frames, 2u);
  EXPECT_EQ(gaps[1].gaps, 1u);
  EXPECT_EQ(gaps[1].longest_gap, 2u);
  ASSERT_EQ(file->notes.size(), 1u);  // the short row is reported
  EXPECT_NE(file->notes[0].find("fewer fields"), std::string::npos);
}

TEST(Mocap, TrcHeaderDisagreementsAreReported) {
  std::string text = small_trc();
  text.replace(text.find("100\t100\t3\t2"), 11, "100\t100\t9\t5");
  auto file = parse_trc(text, "t.trc");
  ASSERT_TRUE(file.ok()) << file.message();
  EXPECT_EQ(file->trial.frame_count(), 3u);  // the data, not the header
  EXPECT_EQ(file->trial.marker_count(), 2u);
  std::string notes;
  for (const auto& n : file->notes) notes += n + "\n";
  EXPECT_NE(notes.find("NumFrames 9"), std::string::npos) << notes;
  EXPECT_NE(notes.find("NumMarkers 5"), std::string::npos) << notes;
}

TEST(Mocap, TrcGarbageNamesLineFrameMarkerAndAxis) {
  std::string text = small_trc();
  text.replace(text.find("4\t5\t6"), 5, "4\tx5\t6");
  auto file = parse_trc(text, "t.trc");
  ASSERT_FALSE(file.ok());
  EXPECT_NE(file.message().find("t.trc:7"), std::string::npos) << file.message();
  EXPECT_NE(file.message().find("frame 1"), std::string::npos) << file.message();
  EXPECT_NE(file.message().find("marker 'B' Y"), std::string::npos) << file.message();
}

TEST(Mocap, TrcTruncatedFinalRowIsAnError) {
  std::string text = small_trc();
  text.pop_back();               // no final newline
  text.erase(text.rfind('\t'));  // and the row cut mid-way
  auto file = parse_trc(text, "t.trc");
  ASSERT_FALSE(file.ok());
  EXPECT_NE(file.message().find("truncated"), std::string::npos) << file.message();
  EXPECT_NE(file.message().find("frame 3"), std::string::npos) << file.message();
  EXPECT_FALSE(parse_trc("hello\n", "x.trc").ok());
  EXPECT_FALSE(parse_trc("PathFileType\t4\n", "x.trc").ok());
  EXPECT_FALSE(read_trc("/nonexistent/x.trc").ok());
}

TEST(Mocap, TrcWithoutRateUsesTheTimeColumn) {
  std::string text = small_trc();
  text.replace(text.find("DataRate\tCameraRate"), 19, "Rate1\tRate2");
  auto file = parse_trc(text, "t.trc");
  ASSERT_TRUE(file.ok()) << file.message();
  EXPECT_NEAR(file->trial.rate_hz, 100.0, 1e-9);
}

}  // namespace
}  // namespace stepmap
