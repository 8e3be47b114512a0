#pragma once
// Colour segmentation of the floor (paper 000, section III-C): obstacles are told from the floor
// by their colour in YUV, each colour class a box of per-channel thresholds learnt from sample
// pixels (the paper sampled obstacle pixels offline; `stepmap segment learn`).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap {

// BT.601 YUV as OpenCV's COLOR_RGB2YUV computes it for 8-bit images: the same 14-bit fixed-point
// arithmetic, so the two agree on every one of the 2^24 colours (tested). The segmentation shader
// repeats this arithmetic; the reference calls this function.
struct Yuv {
  std::uint8_t y = 0, u = 0, v = 0;
};
constexpr Yuv rgb_to_yuv(std::uint32_t r, std::uint32_t g, std::uint32_t b) {
  const int y = (4899 * static_cast<int>(r) + 9617 * static_cast<int>(g) +
                 1868 * static_cast<int>(b) + (1 << 13)) >>
                14;
  const int u = ((static_cast<int>(b) - y) * 8061 + (128 << 14) + (1 << 13)) >> 14;
  const int v = ((static_cast<int>(r) - y) * 14369 + (128 << 14) + (1 << 13)) >> 14;
  const auto clamp8 = [](int x) {
    return static_cast<std::uint8_t>(x < 0 ? 0 : (x > 255 ? 255 : x));
  };
  return {clamp8(y), clamp8(u), clamp8(v)};
}

inline constexpr std::size_t kMaxColourClasses = 8;

struct ColourClass {
  std::string name;
  std::array<std::uint8_t, 3> lo{0, 0, 0}, hi{255, 255, 255};  // inclusive, Y U V
  std::array<std::uint8_t, 3> display{255, 0, 0};              // RGB for pictures
  bool contains(const Yuv& p) const {
    return p.y >= lo[0] && p.y <= hi[0] && p.u >= lo[1] && p.u <= hi[1] && p.v >= lo[2] &&
           p.v <= hi[2];
  }
};

// The thresholds file (YAML): `classes: [{name, y: [lo, hi], u: [lo, hi], v: [lo, hi],
// display: [r, g, b]}, ...]`, at most kMaxColourClasses. Missing, malformed or empty files and
// inverted ranges are errors naming the class and field.
Result<std::vector<ColourClass>> read_colour_classes(const std::string& path);
Status write_colour_classes(const std::string& path, const std::vector<ColourClass>& classes);

struct LearnOptions {
  double trim = 0.005;  // fraction of samples dropped at each end of each channel (outliers)
  int margin = 3;       // levels added on each side of the kept range
};

// A class from sample pixels (RGB) of one obstacle colour: per channel, the range of the samples
// after trimming, widened by the margin. Fewer than 20 samples is an error.
Result<ColourClass> learn_colour_class(const std::string& name,
                                       std::span<const std::array<std::uint8_t, 3>> rgb_samples,
                                       const LearnOptions& options = {});

}  // namespace stepmap
