#include "stepmap/core/point_cloud.h"

#include <bit>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {
static_assert(std::endian::native == std::endian::little,
              "PLY output assumes a little-endian host");
constexpr int kCountDigits = 12;  // up to 10^12 - 1 points
}  // namespace

Result<PlyWriter> PlyWriter::open(const std::string& path) {
  PlyWriter w;
  w.path_ = path;
  w.out_.open(path, std::ios::binary | std::ios::trunc);
  if (!w.out_) return make_error("point cloud: cannot write " + path);
  w.out_ << "ply\nformat binary_little_endian 1.0\ncomment stepmap world points [m]\n"
         << "element vertex ";
  w.count_field_ = w.out_.tellp();
  w.out_ << std::string(kCountDigits, '0') << "\n"
         << "property float x\nproperty float y\nproperty float z\nend_header\n";
  if (!w.out_) return make_error("point cloud: cannot write " + path);
  return w;
}

Status PlyWriter::append(std::span<const std::array<float, 4>> points) {
  buffer_.clear();
  for (const auto& p : points) {
    if (p[3] == 0.0f) continue;
    buffer_.insert(buffer_.end(), {p[0], p[1], p[2]});
  }
  out_.write(reinterpret_cast<const char*>(buffer_.data()),
             static_cast<std::streamsize>(buffer_.size() * sizeof(float)));
  if (!out_) return make_error("point cloud: write to " + path_ + " failed");
  count_ += buffer_.size() / 3;
  return ok_status();
}

Status PlyWriter::close() {
  char digits[kCountDigits + 1];
  std::snprintf(digits, sizeof digits, "%0*llu", kCountDigits,
                static_cast<unsigned long long>(count_));
  out_.seekp(count_field_);
  out_.write(digits, kCountDigits);
  out_.close();
  if (!out_) return make_error("point cloud: finishing " + path_ + " failed");
  return ok_status();
}

namespace {

// Memory: the vertices, 12 bytes each, which the file holds; the count in the header is checked
// against the bytes present (overflow-checked) before anything is allocated.
Result<std::vector<std::array<float, 3>>> read_ply_points_unguarded(const std::string& path) {
  if (auto ok = check_regular_file(path); !ok) return make_error("point cloud: " + ok.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error("point cloud: cannot read " + path);
  std::string line;
  std::getline(in, line);
  if (line != "ply") return make_error("point cloud: " + path + " is not a PLY file");
  std::uint64_t count = 0;
  std::vector<std::string> properties;
  bool binary = false, in_vertex = false;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "format") {
      std::string format;
      words >> format;
      binary = format == "binary_little_endian";
    } else if (key == "element") {
      std::string name;
      words >> name;
      in_vertex = name == "vertex";
      if (!in_vertex) return make_error("point cloud: " + path + " has a '" + name + "' element");
      // Parsed as digits: `>>` into an unsigned type takes "-1" as 2^64 - 1.
      std::string digits;
      words >> digits;
      const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), count);
      if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
        return make_error("point cloud: " + path + ": vertex count '" + digits +
                          "' is not a number of vertices");
      }
    } else if (key == "property" && in_vertex) {
      std::string type, name;
      words >> type >> name;
      if (type != "float") {
        return make_error("point cloud: " + path + ": property " + name + " is " + type +
                          ", not float");
      }
      properties.push_back(name);
    }
  }
  if (line != "end_header") return make_error("point cloud: " + path + ": no end_header");
  if (!binary) return make_error("point cloud: " + path + " is not binary_little_endian");
  if (properties != std::vector<std::string>{"x", "y", "z"}) {
    return make_error("point cloud: " + path + ": vertices must be float x, y, z");
  }
  const std::streampos data = in.tellg();
  in.seekg(0, std::ios::end);
  const auto bytes = static_cast<std::uint64_t>(in.tellg() - data);
  // count * 12 would wrap for a count past 2^60 (and pass): compare by division instead.
  if (bytes % 12 != 0 || bytes / 12 != count) {
    return make_error("point cloud: " + path + " holds " + std::to_string(bytes) +
                      " bytes of vertices for a count of " + std::to_string(count) +
                      " (truncated?)");
  }
  in.seekg(data);
  std::vector<std::array<float, 3>> points(count);
  in.read(reinterpret_cast<char*>(points.data()), static_cast<std::streamsize>(bytes));
  if (!in) return make_error("point cloud: reading " + path + " failed");
  return points;
}

}  // namespace

Result<std::vector<std::array<float, 3>>> read_ply_points(const std::string& path) {
  return guard_reader("point cloud: " + path, [&] { return read_ply_points_unguarded(path); });
}

}  // namespace stepmap
