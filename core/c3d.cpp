// C3D (www.c3d.org): a 512-byte header block, a parameter section of groups and parameters, then
// per frame the 3D points (X, Y, Z, residual word) followed by analog samples. Numbers are in the
// processor format named in the parameter section: Intel (little-endian IEEE), DEC (little-endian
// integers, VAX F floats) or MIPS (big-endian IEEE). Points are IEEE/VAX floats when the scale
// factor is negative, else 16-bit integers times the scale. A negative residual marks a point
// that was not seen.
//
// Every size in the header and the parameter section is checked against the bytes the file holds
// before anything is allocated, with overflow-checked arithmetic: the trial takes at most 3 times
// the bytes of its point data (24-byte positions for 8 or 16 bytes per point in the file).
// The writer is c3d_write.cpp.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>

#include "stepmap/core/file_checks.h"
#include "stepmap/core/mocap.h"

namespace stepmap {

namespace {

constexpr std::size_t kBlock = 512;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// VAX F float: sign, 8-bit exponent (bias 128), 23-bit fraction of 0.1f, stored as two
// little-endian 16-bit words with the sign/exponent word first.
float dec_to_float(const std::uint8_t* b) {
  const std::uint32_t sign = b[1] >> 7;
  const int exponent = ((b[1] & 0x7F) << 1) | (b[0] >> 7);
  const std::uint32_t fraction =
      (std::uint32_t{b[0] & 0x7Fu} << 16) | (std::uint32_t{b[3]} << 8) | b[2];
  if (exponent == 0) return 0.0f;  // VAX zero (and reserved operands) read as 0
  const double v = std::ldexp(1.0 + fraction / 8388608.0, exponent - 129);
  return static_cast<float>(sign ? -v : v);
}

class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, C3dProcessor processor)
      : bytes_(bytes),
        big_endian_(processor == C3dProcessor::kMips),
        dec_(processor == C3dProcessor::kDec) {}

  bool has(std::size_t offset, std::size_t size) const {
    return offset <= bytes_.size() && size <= bytes_.size() - offset;
  }
  std::uint8_t u8(std::size_t o) const { return bytes_[o]; }
  std::int8_t i8(std::size_t o) const { return static_cast<std::int8_t>(bytes_[o]); }
  std::uint16_t u16(std::size_t o) const {
    return big_endian_ ? static_cast<std::uint16_t>((bytes_[o] << 8) | bytes_[o + 1])
                       : static_cast<std::uint16_t>(bytes_[o] | (bytes_[o + 1] << 8));
  }
  std::int16_t i16(std::size_t o) const { return static_cast<std::int16_t>(u16(o)); }
  float f32(std::size_t o) const {
    if (dec_) return dec_to_float(&bytes_[o]);
    std::uint32_t u = 0;
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t byte = bytes_[o + static_cast<std::size_t>(i)];
      u |= big_endian_ ? byte << (8 * (3 - i)) : byte << (8 * i);
    }
    return std::bit_cast<float>(u);
  }

 private:
  std::span<const std::uint8_t> bytes_;
  bool big_endian_;
  bool dec_;
};

struct Parameter {
  int type = 0;                 // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dimensions;  // first dimension varies fastest
  std::size_t data_offset = 0;  // in the file
  std::size_t count = 0;        // elements: the product of the dimensions, inside the section
};

// The product of a parameter's dimensions (up to 255 of up to 255 each), or nullopt when it does
// not fit std::size_t: an unchecked product wraps and passes the size check.
std::optional<std::size_t> element_count(const std::vector<int>& dimensions) {
  std::size_t n = 1;
  for (int d : dimensions) {
    const auto next = checked_mul(n, static_cast<std::size_t>(d));
    if (!next) return std::nullopt;
    n = *next;
  }
  return n;
}

// A count stored in a 16-bit parameter, 0..65535: C3D writes counts above 32767 into signed words,
// so -32768..-1 read as 32768..65535. nullopt for anything else (a float parameter may hold any
// value; casting it to an integer type unchecked is undefined behaviour).
std::optional<std::size_t> as_word(double v) {
  const auto i = integer_in_range<std::int32_t>(v);
  if (!i || *i < -32768 || *i > 65535) return std::nullopt;
  return static_cast<std::size_t>(*i < 0 ? *i + 65536 : *i);
}

// A parameter's value for a note: shortest round-trip digits, whatever the value.
std::string show(double v) {
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc() ? std::string(buffer, ptr) : std::string("?");
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trim_right(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

Result<MocapFile> parse_c3d_unguarded(std::span<const std::uint8_t> bytes,
                                      const std::string& name) {
  if (bytes.size() < kBlock) {
    return make_error(name + ": truncated C3D: " + std::to_string(bytes.size()) +
                      " bytes, shorter than the 512-byte header");
  }
  if (bytes[1] != 0x50) {
    return make_error(name + ": not a C3D file (header byte 2 is " + std::to_string(bytes[1]) +
                      ", expected 0x50)");
  }
  const std::size_t parameter_block = bytes[0];
  if (parameter_block < 2) {
    return make_error(name + ": corrupt C3D header: parameter block " +
                      std::to_string(parameter_block));
  }
  const std::size_t parameter_start = (parameter_block - 1) * kBlock;
  if (parameter_start + 4 > bytes.size()) {
    return make_error(name + ": truncated C3D: the parameter section at byte " +
                      std::to_string(parameter_start) + " is past the end of the file");
  }
  const std::uint8_t processor_code = bytes[parameter_start + 3];
  if (processor_code < 84 || processor_code > 86) {
    return make_error(name + ": corrupt C3D parameter header: processor type " +
                      std::to_string(processor_code) + " (expected 84 Intel, 85 DEC, 86 MIPS)");
  }
  const auto processor = static_cast<C3dProcessor>(processor_code);
  const ByteReader in(bytes, processor);
  MocapFile file;
  auto note = [&](std::string s) {
    file.notes.push_back(std::move(s));
  };

  // Header (16-bit words in the processor's format).
  const std::size_t header_points = in.u16(2);
  const std::size_t analog_per_frame = in.u16(4);
  const std::size_t first_frame = in.u16(6);
  const std::size_t last_frame = in.u16(8);
  const float header_scale = in.f32(12);
  const std::size_t header_data_start = in.u16(16);
  const float header_rate = in.f32(20);

  // Parameter section: a linked list of groups (negative id) and parameters (positive id).
  std::size_t parameter_blocks = bytes[parameter_start + 2];
  std::size_t section_end = parameter_start + parameter_blocks * kBlock;
  if (section_end > bytes.size()) {
    note("parameter section claims " + std::to_string(parameter_blocks) +
         " blocks, past the end of the file; read up to the end");
    section_end = bytes.size();
  }
  std::map<int, std::string> group_names;
  std::vector<std::pair<int, std::pair<std::string, Parameter>>> raw_parameters;
  std::size_t pos = parameter_start + 4;
  while (pos + 2 <= section_end) {
    const int name_length = std::abs(static_cast<int>(in.i8(pos)));
    const int id = in.i8(pos + 1);
    if (name_length == 0 || id == 0) break;
    const std::size_t name_at = pos + 2;
    const std::size_t offset_at = name_at + static_cast<std::size_t>(name_length);
    if (offset_at + 2 > section_end) {
      return make_error(name + ": corrupt C3D parameter section: entry at byte " +
                        std::to_string(pos) + " runs past the section");
    }
    const std::string entry_name = upper(std::string(reinterpret_cast<const char*>(&bytes[name_at]),
                                                     static_cast<std::size_t>(name_length)));
    const std::size_t next_offset = in.u16(offset_at);
    if (id < 0) {
      group_names[-id] = entry_name;
    } else {
      Parameter p;
      std::size_t at = offset_at + 2;
      if (at + 2 > section_end) {
        return make_error(name + ": corrupt C3D parameter '" + entry_name + "': truncated");
      }
      p.type = in.i8(at);
      const std::size_t dims = in.u8(at + 1);
      at += 2;
      if (at + dims > section_end) {
        return make_error(name + ": corrupt C3D parameter '" + entry_name + "': truncated");
      }
      for (std::size_t d = 0; d < dims; ++d) p.dimensions.push_back(in.u8(at + d));
      at += dims;
      p.data_offset = at;
      if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4) {
        return make_error(name + ": corrupt C3D parameter '" + entry_name + "': data type " +
                          std::to_string(p.type));
      }
      const auto count = element_count(p.dimensions);
      const auto size =
          count ? checked_mul(*count, static_cast<std::size_t>(std::abs(p.type))) : std::nullopt;
      if (!size || *size > section_end - at) {
        return make_error(name + ": corrupt C3D parameter '" + entry_name +
                          "': its data runs past the parameter section");
      }
      p.count = *count;
      raw_parameters.push_back({id, {entry_name, p}});
    }
    if (next_offset == 0) break;
    pos = offset_at + next_offset;
  }
  std::map<std::string, Parameter> parameters;
  for (auto& [id, entry] : raw_parameters) {
    const auto group = group_names.find(id);
    const std::string group_name = group == group_names.end() ? "?" : group->second;
    parameters[group_name + ":" + entry.first] = entry.second;
  }
  auto find = [&](const std::string& key) -> const Parameter* {
    const auto it = parameters.find(key);
    return it == parameters.end() ? nullptr : &it->second;
  };
  // The first element of a numeric parameter; false when it has none (bounds checked again here,
  // so no element is read outside the parameter's data).
  auto number = [&](const std::string& key, double& out) {
    const Parameter* p = find(key);
    if (!p || p->count < 1 || p->type == -1) return false;
    if (!in.has(p->data_offset, static_cast<std::size_t>(p->type))) return false;
    switch (p->type) {
      case 1:
        out = in.u8(p->data_offset);
        return true;
      case 2:
        out = in.i16(p->data_offset);
        return true;
      case 4:
        out = in.f32(p->data_offset);
        return true;
      default:
        return false;
    }
  };
  auto strings = [&](const std::string& key) {
    std::vector<std::string> out;
    const Parameter* p = find(key);
    if (!p || p->type != -1) return out;
    if (p->dimensions.empty()) return out;
    const std::size_t length = static_cast<std::size_t>(p->dimensions[0]);
    const std::size_t count =
        p->dimensions.size() > 1 ? p->count / std::max<std::size_t>(length, 1) : 1;
    if (count * length > p->count || !in.has(p->data_offset, p->count)) return out;
    for (std::size_t i = 0; i < count; ++i) {
      out.push_back(trim_right(
          std::string(reinterpret_cast<const char*>(&bytes[p->data_offset + i * length]), length)));
    }
    return out;
  };

  // Point count, scale, rate and data start: the header is authoritative for the data layout;
  // POINT parameters that disagree are reported.
  double value = 0;
  std::size_t points = header_points;
  if (number("POINT:USED", value) && as_word(value) != points) {
    note("POINT:USED " + show(value) + " but the header says " + std::to_string(points) +
         " points; the header is used");
  }
  double scale = header_scale;
  if (number("POINT:SCALE", value) && value != scale) {
    note("POINT:SCALE " + show(value) + " but the header says " + show(scale) +
         "; the header is used");
  }
  if (!std::isfinite(scale) || scale == 0) {
    return make_error(name + ": corrupt C3D header: point scale factor " + show(scale));
  }
  double rate = header_rate;
  if (!(rate > 0) || !std::isfinite(rate)) {
    if (number("POINT:RATE", value) && value > 0 && std::isfinite(value)) {
      note("header frame rate invalid; POINT:RATE " + show(value) + " used");
      rate = value;
    } else {
      return make_error(name + ": corrupt C3D: no valid frame rate in the header or POINT:RATE");
    }
  }
  std::size_t data_start = header_data_start;
  if (number("POINT:DATA_START", value) && as_word(value) != data_start) {
    note("POINT:DATA_START " + show(value) + " but the header says block " +
         std::to_string(data_start) + "; the header is used");
  }
  if (data_start < parameter_block + 1) {
    return make_error(name + ": corrupt C3D header: data start block " +
                      std::to_string(data_start) + " overlaps the parameter section");
  }
  if (first_frame == 0) {
    return make_error(name + ": corrupt C3D header: first frame 0 (C3D numbers frames from 1)");
  }
  if (last_frame < first_frame) {
    return make_error(name + ": corrupt C3D header: last frame " + std::to_string(last_frame) +
                      " before first frame " + std::to_string(first_frame));
  }
  const std::size_t frames = last_frame - first_frame + 1;
  if (number("POINT:FRAMES", value) && as_word(value) != frames) {
    note("POINT:FRAMES " + show(value) + " but the header spans " + std::to_string(frames) +
         " frames; the header is used");
  }

  std::vector<std::string> labels = strings("POINT:LABELS");
  for (int extra = 2; labels.size() < points && extra < 100; ++extra) {
    const auto more = strings("POINT:LABELS" + std::to_string(extra));
    if (more.empty()) break;
    labels.insert(labels.end(), more.begin(), more.end());
  }
  if (labels.size() < points) {
    note(std::to_string(points - labels.size()) + " points have no label; named M<n>");
  }
  labels.resize(points);
  for (std::size_t i = 0; i < points; ++i) {
    if (labels[i].empty()) labels[i] = "M" + std::to_string(i + 1);
  }
  std::string units = "mm";
  if (const auto u = strings("POINT:UNITS"); !u.empty() && !u[0].empty()) {
    units = u[0];
  } else {
    note("POINT:UNITS missing; millimetres assumed");
  }
  auto per_metre = units_per_metre(units);
  if (!per_metre) return make_error(name + ": POINT:UNITS: " + per_metre.message());
  file.units = units;

  // The point and analog data the header describes must be in the file before the trial is
  // allocated: a 32 KB file can claim 65535 frames of 65535 points. The counts are 16-bit words,
  // so these products fit 64 bits; they are checked anyway, as every size from a file is.
  const bool float_data = scale < 0;
  const std::size_t value_size = float_data ? 4 : 2;
  const auto values_per_frame = checked_add(points * 4, analog_per_frame);
  const auto frame_size_checked =
      values_per_frame ? checked_mul(*values_per_frame, value_size) : std::nullopt;
  const auto data_size =
      frame_size_checked ? checked_mul(frames, *frame_size_checked) : std::nullopt;
  const std::size_t data_offset = (data_start - 1) * kBlock;
  if (!data_size) return make_error(name + ": corrupt C3D header: the data size overflows");
  const std::size_t frame_size = *frame_size_checked;
  if (!in.has(data_offset, *data_size)) {
    // Name the first frame the file does not hold, as a reader walking the frames would.
    const std::size_t held = bytes.size() > data_offset ? bytes.size() - data_offset : 0;
    const std::size_t f = std::min(frames - 1, held / std::max<std::size_t>(frame_size, 1));
    const std::size_t frame_at = data_offset + f * frame_size;
    return make_error(name + ": truncated C3D: frame " + std::to_string(first_frame + f) + " of " +
                      std::to_string(first_frame) + ".." + std::to_string(last_frame) +
                      " needs bytes " + std::to_string(frame_at) + ".." +
                      std::to_string(frame_at + frame_size) + " but the file has " +
                      std::to_string(bytes.size()));
  }
  MocapTrial& trial = file.trial;
  trial.rate_hz = rate;
  trial.first_frame = static_cast<std::uint32_t>(first_frame);
  trial.labels = labels;
  trial.times.resize(frames);
  trial.positions.assign(frames * points, Eigen::Vector3d(kNaN, kNaN, kNaN));
  const double point_scale = std::fabs(scale);
  for (std::size_t f = 0; f < frames; ++f) {
    const std::size_t frame_at = data_offset + f * frame_size;
    trial.times[f] = static_cast<double>(first_frame - 1 + f) / rate;
    for (std::size_t m = 0; m < points; ++m) {
      const std::size_t at = frame_at + m * 4 * value_size;
      double xyz[3];
      bool seen = false;
      if (float_data) {
        for (int a = 0; a < 3; ++a) xyz[a] = in.f32(at + 4 * static_cast<std::size_t>(a));
        const float residual = in.f32(at + 12);
        seen = residual >= 0;
      } else {
        for (int a = 0; a < 3; ++a) {
          xyz[a] = in.i16(at + 2 * static_cast<std::size_t>(a)) * point_scale;
        }
        seen = in.i16(at + 6) >= 0;
      }
      seen = seen && std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]);
      if (seen) {
        trial.at(f, m) =
            Eigen::Vector3d(xyz[0] / *per_metre, xyz[1] / *per_metre, xyz[2] / *per_metre);
      }
    }
  }
  if (frames == 0 || points == 0) note("the file holds no point data");
  if (frames > 0) {
    if (auto ok = validate(trial); !ok) return make_error(name + ": " + ok.message());
  }
  return file;
}

}  // namespace

Result<MocapFile> parse_c3d(std::span<const std::uint8_t> bytes, const std::string& name) {
  try {
    return parse_c3d_unguarded(bytes, name);
  } catch (const std::exception& e) {  // std::bad_alloc: sizes are checked, but nothing escapes
    return make_error(name + ": cannot read C3D: " + e.what());
  }
}

Result<MocapFile> read_c3d(const std::string& path) {
  auto bytes = read_file_bounded(path, kMaxDataFileBytes);
  if (!bytes) return bytes.error();
  const std::span<const std::uint8_t> view(reinterpret_cast<const std::uint8_t*>(bytes->data()),
                                           bytes->size());
  return parse_c3d(view, path);
}

}  // namespace stepmap
