#include "stepmap/core/file_checks.h"

#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <span>
#include <utility>
#include <vector>

namespace stepmap {

namespace fs = std::filesystem;

namespace {

const char* type_name(fs::file_type type) {
  switch (type) {
    case fs::file_type::directory:
      return "a directory";
    case fs::file_type::block:
    case fs::file_type::character:
      return "a device";
    case fs::file_type::fifo:
      return "a pipe";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "not a plain file";
  }
}

std::uint32_t be32(const std::uint8_t* b) {
  return (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) | (std::uint32_t{b[2]} << 8) |
         b[3];
}
std::uint32_t be16(const std::uint8_t* b) {
  return (std::uint32_t{b[0]} << 8) | b[1];
}

struct ImageSize {
  std::uint64_t width = 0, height = 0;
};

// PNG: the IHDR chunk comes first, width and height as big-endian 32-bit words.
Result<ImageSize> png_size(std::span<const std::uint8_t> b) {
  if (b.size() < 24 || std::memcmp(&b[12], "IHDR", 4) != 0) {
    return make_error("PNG without an IHDR chunk at its start");
  }
  return ImageSize{be32(&b[16]), be32(&b[20])};
}

// JPEG: the size is in the first start-of-frame segment (SOF0..SOF15 but DHT, JPG and DAC).
Result<ImageSize> jpeg_size(std::span<const std::uint8_t> b) {
  std::size_t pos = 2;
  while (pos + 4 <= b.size()) {
    if (b[pos] != 0xFF) {
      return make_error("JPEG segment without its 0xFF marker at byte " + std::to_string(pos));
    }
    const std::uint8_t marker = b[pos + 1];
    if (marker == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length field
      pos += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) break;  // end of image or start of scan: no frame
    const std::size_t length = be16(&b[pos + 2]);
    if (length < 2) return make_error("JPEG segment of length " + std::to_string(length));
    const bool sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (pos + 9 > b.size() || length < 7) break;
      return ImageSize{be16(&b[pos + 7]), be16(&b[pos + 5])};
    }
    pos += 2 + length;
  }
  return make_error("JPEG without a frame header (SOF) before its scan data");
}

// PNM: "P<n>", then width and height as decimal text, with blanks and '#' comments between.
Result<ImageSize> pnm_size(std::span<const std::uint8_t> b) {
  std::size_t pos = 2;
  std::uint64_t dims[2] = {0, 0};
  for (std::uint64_t& d : dims) {
    while (pos < b.size() && (std::isspace(b[pos]) || b[pos] == '#')) {
      if (b[pos] == '#') {
        while (pos < b.size() && b[pos] != '\n' && b[pos] != '\r') ++pos;
      } else {
        ++pos;
      }
    }
    std::size_t digits = 0;
    while (pos < b.size() && b[pos] >= '0' && b[pos] <= '9') {
      if (++digits > 10) return make_error("PNM with a size of more than 10 digits");
      d = d * 10 + static_cast<std::uint64_t>(b[pos++] - '0');
    }
    if (digits == 0) return make_error("PNM header without its width and height");
  }
  return ImageSize{dims[0], dims[1]};
}

// TIFF: ImageWidth (256) and ImageLength (257) in the first image file directory.
Result<ImageSize> tiff_size(std::span<const std::uint8_t> b) {
  const bool big_endian = b[0] == 'M';
  auto u16 = [&](std::size_t o) -> std::uint32_t {
    return big_endian ? be16(&b[o]) : (std::uint32_t{b[o + 1]} << 8) | b[o];
  };
  auto u32 = [&](std::size_t o) -> std::uint32_t {
    return big_endian ? be32(&b[o])
                      : (std::uint32_t{b[o + 3]} << 24) | (std::uint32_t{b[o + 2]} << 16) |
                            (std::uint32_t{b[o + 1]} << 8) | b[o];
  };
  if (b.size() < 8) return make_error("TIFF shorter than its 8-byte header");
  const std::size_t ifd = u32(4);
  if (ifd > b.size() || b.size() - ifd < 2) {
    return make_error("TIFF whose first directory (byte " + std::to_string(ifd) +
                      ") is past the end of the file");
  }
  const std::size_t entries = u16(ifd);
  if ((b.size() - ifd - 2) / 12 < entries) {
    return make_error("TIFF whose first directory runs past the end of the file");
  }
  ImageSize size;
  for (std::size_t e = 0; e < entries; ++e) {
    const std::size_t at = ifd + 2 + 12 * e;
    const std::uint32_t tag = u16(at), type = u16(at + 2);
    if (tag != 256 && tag != 257) continue;
    const std::uint64_t value = type == 3 ? u16(at + 8) : type == 4 ? u32(at + 8) : 0;
    (tag == 256 ? size.width : size.height) = value;
  }
  return size;
}

// "PNG", "PNG or PNM", "PNG, JPEG or PNM": the formats of a mask, for messages.
std::string format_names(unsigned formats) {
  std::vector<const char*> names;
  for (const auto& [bit, name] : {std::pair{kImagePng, "PNG"}, std::pair{kImageJpeg, "JPEG"},
                                  std::pair{kImagePnm, "PNM"}, std::pair{kImageTiff, "TIFF"}}) {
    if (formats & bit) names.push_back(name);
  }
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ");
    out += names[i];
  }
  return out;
}

}  // namespace

Status check_regular_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) {
    return make_error(path + ": cannot open: no such file");
  }
  if (ec) return make_error(path + ": cannot open: " + ec.message());
  if (!fs::is_regular_file(status)) {
    return make_error(path + ": not a regular file (" + type_name(status.type()) + ")");
  }
  return ok_status();
}

Result<std::string> read_file_bounded(const std::string& path, std::uint64_t max_bytes) {
  STEPMAP_TRY(check_regular_file(path));
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return make_error(path + ": cannot open: " + ec.message());
  if (size > max_bytes) {
    return make_error(path + ": " + std::to_string(size) + " bytes, more than the " +
                      std::to_string(max_bytes) + " this reader accepts");
  }
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) return make_error(path + ": cannot open");
    std::string bytes(static_cast<std::size_t>(size), '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    if (in.bad()) return make_error(path + ": read failed");
    // A file that shrank since its size was taken yields what it holds; one that grew, its first
    // `size` bytes: never more than the cap.
    bytes.resize(static_cast<std::size_t>(in.gcount()));
    return bytes;
  } catch (const std::exception& e) {
    return make_error(path + ": read failed: " + e.what());
  }
}

Result<std::string> read_text_file(const std::string& path, std::uint64_t max_bytes) {
  auto text = read_file_bounded(path, max_bytes);
  if (!text) return text;
  if (const auto nul = text->find('\0'); nul != std::string::npos) {
    return make_error(path + ": not a text file (a NUL byte at byte " + std::to_string(nul) + ")");
  }
  return text;
}

std::optional<std::size_t> checked_mul(std::size_t a, std::size_t b) {
  std::size_t product = 0;
  if (__builtin_mul_overflow(a, b, &product)) return std::nullopt;
  return product;
}

std::optional<std::size_t> checked_add(std::size_t a, std::size_t b) {
  std::size_t sum = 0;
  if (__builtin_add_overflow(a, b, &sum)) return std::nullopt;
  return sum;
}

Status decode_image_file(const std::string& path, unsigned formats, int cv_flags, cv::Mat& out) {
  auto file = read_file_bounded(path, kMaxDataFileBytes);
  if (!file) return file.error();
  const std::span<const std::uint8_t> b(reinterpret_cast<const std::uint8_t*>(file->data()),
                                        file->size());
  auto starts = [&](const char* magic, std::size_t n) {
    return b.size() >= n && std::memcmp(b.data(), magic, n) == 0;
  };
  Result<ImageSize> size = make_error("");
  if ((formats & kImagePng) && starts("\x89PNG\r\n\x1a\n", 8)) {
    size = png_size(b);
  } else if ((formats & kImageJpeg) && starts("\xFF\xD8\xFF", 3)) {
    size = jpeg_size(b);
  } else if ((formats & kImagePnm) && b.size() >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') {
    size = pnm_size(b);
  } else if ((formats & kImageTiff) && (starts("II*\0", 4) || starts("MM\0*", 4))) {
    size = tiff_size(b);
  } else {
    return make_error(path + ": not a " + format_names(formats) +
                      " image (its first bytes match none of their signatures)");
  }
  if (!size) return make_error(path + ": " + size.message());
  if (size->width == 0 || size->height == 0 || size->width > kMaxImagePixels / size->height) {
    return make_error(path + ": image header gives " + std::to_string(size->width) + "x" +
                      std::to_string(size->height) + " pixels (1 to " +
                      std::to_string(kMaxImagePixels) + " accepted)");
  }
  try {
    out = cv::imdecode(cv::Mat(1, static_cast<int>(b.size()), CV_8UC1, file->data()), cv_flags);
  } catch (const std::exception& e) {  // cv::Exception, std::bad_alloc
    return make_error(path + ": cannot decode image: " + e.what());
  }
  if (out.empty()) return make_error(path + ": cannot decode image (damaged or truncated)");
  return ok_status();
}

}  // namespace stepmap
