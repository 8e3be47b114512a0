#pragma once
// World point clouds as binary little-endian PLY (x, y, z as float), written as they come: the
// header's vertex count is a fixed-width field, filled in when the writer closes, so a mapping
// run streams every frame's points without holding them.
#include <array>
#include <cstdint>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap {

class PlyWriter {
 public:
  static Result<PlyWriter> open(const std::string& path);
  // Appends the points whose 4th component is non-zero (the depth path's valid flag).
  Status append(std::span<const std::array<float, 4>> points);
  // Writes the count into the header; the file is complete only after this.
  Status close();
  std::uint64_t count() const { return count_; }

 private:
  PlyWriter() = default;
  std::string path_;
  std::ofstream out_;
  std::streampos count_field_{};
  std::uint64_t count_ = 0;
  std::vector<float> buffer_;
};

// Reads a binary little-endian PLY of float x, y, z vertices (what PlyWriter writes; other
// properties or formats are refused with the reason).
Result<std::vector<std::array<float, 3>>> read_ply_points(const std::string& path);

}  // namespace stepmap
