#pragma once
// Depth images in metres (float, NaN = no measurement) and their file forms: Z-depth as 16-bit
// PNG with a depth scale in counts per metre (TUM RGB-D: 5000; millimetres: 1000; 0 = no
// measurement), radial ToF distance as float32 TIFF.
#include <cstdint>
#include <string>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap {

struct DepthImage {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<float> metres;  // row-major, row 0 at the top; NaN where nothing was measured

  DepthImage() = default;
  DepthImage(std::uint32_t w, std::uint32_t h) : width(w), height(h), metres(std::size_t{w} * h) {}
  float at(std::uint32_t x, std::uint32_t y) const { return metres[std::size_t{y} * width + x]; }
};

Result<DepthImage> read_depth_png16(const std::string& path, double counts_per_metre);
// Depths beyond 65535 counts are an error (the caller picks a scale that fits its range).
Status write_depth_png16(const std::string& path, const DepthImage& depth, double counts_per_metre);
Result<DepthImage> read_depth_tiff(const std::string& path);
Status write_depth_tiff(const std::string& path, const DepthImage& depth);

}  // namespace stepmap
