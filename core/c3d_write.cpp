// Writing C3D files (the reader and the format's description are in c3d.cpp): a header block,
// the parameter section the readers need (POINT, ANALOG, TRIAL), then the points per frame, in
// the processor format asked for.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include "stepmap/core/mocap.h"

#include "stepmap/core/atomic_file.h"

namespace stepmap {

namespace {

constexpr std::size_t kBlock = 512;

// VAX F float (see c3d.cpp's reader): the nearest one to f, 0 outside its range.
void float_to_dec(float f, std::uint8_t* b) {
  std::memset(b, 0, 4);
  if (f == 0.0f || !std::isfinite(f)) return;
  int e = 0;
  const double m = std::frexp(std::fabs(static_cast<double>(f)), &e);  // f = m 2^e, m in [0.5, 1)
  const int exponent = e + 128;
  if (exponent <= 0 || exponent > 255) return;  // outside VAX F's range: written as 0
  const auto fraction =
      static_cast<std::uint32_t>(std::llround((m * 2.0 - 1.0) * 8388608.0)) & 0x7FFFFFu;
  b[1] = static_cast<std::uint8_t>(((f < 0) ? 0x80 : 0) | (exponent >> 1));
  b[0] = static_cast<std::uint8_t>(((exponent & 1) << 7) | (fraction >> 16));
  b[3] = static_cast<std::uint8_t>(fraction >> 8);
  b[2] = static_cast<std::uint8_t>(fraction);
}

class ByteWriter {
 public:
  explicit ByteWriter(C3dProcessor processor)
      : big_endian_(processor == C3dProcessor::kMips), dec_(processor == C3dProcessor::kDec) {}
  std::vector<std::uint8_t> bytes;

  void u8(std::uint8_t v) { bytes.push_back(v); }
  void i8(std::int8_t v) { bytes.push_back(static_cast<std::uint8_t>(v)); }
  void u16(std::uint16_t v) {
    if (big_endian_) {
      u8(static_cast<std::uint8_t>(v >> 8));
      u8(static_cast<std::uint8_t>(v));
    } else {
      u8(static_cast<std::uint8_t>(v));
      u8(static_cast<std::uint8_t>(v >> 8));
    }
  }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void f32(float v) {
    std::uint8_t b[4];
    if (dec_) {
      float_to_dec(v, b);
    } else {
      const auto u = std::bit_cast<std::uint32_t>(v);
      for (int i = 0; i < 4; ++i) {
        b[i] = static_cast<std::uint8_t>(big_endian_ ? u >> (8 * (3 - i)) : u >> (8 * i));
      }
    }
    bytes.insert(bytes.end(), b, b + 4);
  }
  void text(const std::string& s) { bytes.insert(bytes.end(), s.begin(), s.end()); }
  void put_u16(std::size_t at, std::uint16_t v) {
    if (big_endian_) {
      bytes[at] = static_cast<std::uint8_t>(v >> 8);
      bytes[at + 1] = static_cast<std::uint8_t>(v);
    } else {
      bytes[at] = static_cast<std::uint8_t>(v);
      bytes[at + 1] = static_cast<std::uint8_t>(v >> 8);
    }
  }
  void pad_to_block() { bytes.resize((bytes.size() + kBlock - 1) / kBlock * kBlock, 0); }

 private:
  bool big_endian_;
  bool dec_;
};

}  // namespace

Result<std::vector<std::uint8_t>> encode_c3d(const MocapTrial& trial,
                                             const C3dWriteOptions& options) {
  STEPMAP_TRY(validate(trial));
  auto per_metre = units_per_metre(options.units);
  if (!per_metre) return per_metre.error();
  if (trial.marker_count() > 65535 || trial.frame_count() == 0 ||
      trial.first_frame + trial.frame_count() - 1 > 65535 || trial.first_frame == 0) {
    return make_error("C3D: frames must be numbered 1..65535 and markers fit 16 bits");
  }
  if (!options.float_data && !(options.integer_scale > 0)) {
    return make_error("C3D: integer data needs a positive scale");
  }
  const float scale = options.float_data ? -1.0f : static_cast<float>(options.integer_scale);
  const std::size_t points = trial.marker_count();
  std::size_t label_length = 4;
  for (const std::string& l : trial.labels) label_length = std::max(label_length, l.size());
  if (label_length > 255) return make_error("C3D: a label is longer than 255 characters");
  if (points > 255) return make_error("C3D writer: more than 255 markers is not supported");

  ByteWriter out(options.processor);
  // Parameter section first (into its own writer), so its block count is known.
  ByteWriter params(options.processor);
  params.u8(1);
  params.u8(0x50);
  params.u8(0);  // block count, patched below
  params.u8(static_cast<std::uint8_t>(options.processor));
  std::size_t last_offset_at = 0;
  auto group = [&](const std::string& group_name, int id) {
    params.i8(static_cast<std::int8_t>(group_name.size()));
    params.i8(static_cast<std::int8_t>(-id));
    params.text(group_name);
    last_offset_at = params.bytes.size();
    params.u16(3);  // offset field (2) + description length (1)
    params.u8(0);
  };
  // Each parameter: header, dimensions, data, empty description; data written by `body`.
  auto parameter = [&](const std::string& parameter_name, int group_id, int type,
                       std::vector<int> dimensions, auto&& body) {
    params.i8(static_cast<std::int8_t>(parameter_name.size()));
    params.i8(static_cast<std::int8_t>(group_id));
    params.text(parameter_name);
    last_offset_at = params.bytes.size();
    params.u16(0);
    const std::size_t start = params.bytes.size();
    params.i8(static_cast<std::int8_t>(type));
    params.u8(static_cast<std::uint8_t>(dimensions.size()));
    for (int d : dimensions) params.u8(static_cast<std::uint8_t>(d));
    body();
    params.u8(0);
    params.put_u16(last_offset_at, static_cast<std::uint16_t>(params.bytes.size() - start + 2));
  };
  const std::size_t frame_count = trial.frame_count();
  group("POINT", 1);
  parameter("USED", 1, 2, {}, [&] { params.i16(static_cast<std::int16_t>(points)); });
  parameter("SCALE", 1, 4, {}, [&] { params.f32(scale); });
  parameter("RATE", 1, 4, {}, [&] { params.f32(static_cast<float>(trial.rate_hz)); });
  const std::size_t data_start_param_at = params.bytes.size();
  parameter("DATA_START", 1, 2, {}, [&] { params.i16(0); });
  parameter("FRAMES", 1, 2, {}, [&] { params.u16(static_cast<std::uint16_t>(frame_count)); });
  parameter("UNITS", 1, -1, {static_cast<int>(options.units.size())},
            [&] { params.text(options.units); });
  parameter("LABELS", 1, -1, {static_cast<int>(label_length), static_cast<int>(points)}, [&] {
    for (const std::string& l : trial.labels) {
      params.text(l);
      for (std::size_t i = l.size(); i < label_length; ++i) params.u8(' ');
    }
  });
  group("ANALOG", 2);
  parameter("USED", 2, 2, {}, [&] { params.i16(0); });
  parameter("RATE", 2, 4, {}, [&] { params.f32(static_cast<float>(trial.rate_hz)); });
  params.put_u16(last_offset_at, 0);  // the last entry ends the list
  params.pad_to_block();
  const std::size_t parameter_blocks = params.bytes.size() / kBlock;
  if (parameter_blocks > 255) return make_error("C3D: parameter section too large");
  params.bytes[2] = static_cast<std::uint8_t>(parameter_blocks);
  const std::size_t data_start = 2 + parameter_blocks;
  // DATA_START's value sits after its name, offset, type and dimension count.
  params.put_u16(data_start_param_at + 2 + 10 + 2 + 2, static_cast<std::uint16_t>(data_start));

  // Header block.
  out.u8(2);
  out.u8(0x50);
  out.u16(static_cast<std::uint16_t>(points));
  out.u16(0);  // analog measurements per frame
  out.u16(static_cast<std::uint16_t>(trial.first_frame));
  out.u16(static_cast<std::uint16_t>(trial.first_frame + frame_count - 1));
  out.u16(0);  // max interpolation gap
  out.f32(scale);
  out.u16(static_cast<std::uint16_t>(data_start));
  out.u16(0);  // analog samples per frame
  out.f32(static_cast<float>(trial.rate_hz));
  out.pad_to_block();
  out.bytes.insert(out.bytes.end(), params.bytes.begin(), params.bytes.end());

  for (std::size_t f = 0; f < frame_count; ++f) {
    for (std::size_t m = 0; m < points; ++m) {
      const Eigen::Vector3d& p = trial.at(f, m);
      const bool seen = marker_seen(p);
      if (options.float_data) {
        for (int a = 0; a < 3; ++a) {
          out.f32(seen ? static_cast<float>(p[a] * *per_metre) : 0.0f);
        }
        out.f32(seen ? 0.0f : -1.0f);
      } else {
        for (int a = 0; a < 3; ++a) {
          const double counts = seen ? std::round(p[a] * *per_metre / options.integer_scale) : 0;
          if (counts < -32768 || counts > 32767) {
            return make_error("C3D: marker '" + trial.labels[m] + "' at frame " +
                              std::to_string(trial.first_frame + f) +
                              " does not fit 16-bit integers at scale " +
                              std::to_string(options.integer_scale));
          }
          out.i16(static_cast<std::int16_t>(counts));
        }
        out.i16(seen ? 0 : -1);
      }
    }
  }
  out.pad_to_block();
  return std::move(out.bytes);
}

static Status write_c3d_direct(const std::string& path, const MocapTrial& trial,
                               const C3dWriteOptions& options) {
  auto bytes = encode_c3d(trial, options);
  if (!bytes) return make_error(path + ": " + bytes.message());
  std::ofstream out(path, std::ios::binary);
  if (!out) return make_error(path + ": cannot write");
  out.write(reinterpret_cast<const char*>(bytes->data()),
            static_cast<std::streamsize>(bytes->size()));
  if (!out) return make_error(path + ": write failed");
  return ok_status();
}

Status write_c3d(const std::string& path, const MocapTrial& trial, const C3dWriteOptions& options) {
  return write_atomically(path, [&](const std::string& temporary) {
    return write_c3d_direct(temporary, trial, options);
  });
}
}  // namespace stepmap
