#pragma once
// Guards the file readers in core/ share, so a hostile or damaged file costs an error message, not
// an abort or gigabytes: a path must name a regular file (a directory read as a stream throws
// std::ios_base::failure); a file is read whole only up to a stated cap; sizes taken from a file
// are multiplied with overflow checks; a number from a file becomes an integer only when it is one
// and fits (a plain cast of NaN, 1e30 or -1 to an unsigned type is undefined behaviour); and an
// image is decoded only in the formats its reader expects, recognised by their magic bytes, and
// only when the size its header gives is within a cap (cv::imread tries every decoder it has, and
// allocates the header's size before reading the data). Every error names the file.
// docs/FORMATS.md states each reader's bound.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>

#include "stepmap/base/result.h"

namespace cv {
class Mat;
}

namespace stepmap {

// Caps on the bytes a reader takes into memory.
inline constexpr std::uint64_t kMaxDataFileBytes = std::uint64_t{1} << 30;  // TRC, C3D, CSV, images
inline constexpr std::uint64_t kMaxYamlFileBytes = std::uint64_t{1} << 20;  // yaml-cpp documents
inline constexpr std::uint64_t kMaxCalibrationFileBytes = std::uint64_t{16} << 20;
// Pixels an image header may claim (OpenCV's own cap is 2^30): 1 GiB as float32.
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 28;

// Ok when `path` names a regular file (symlinks followed); else "PATH: not a regular file" or
// "PATH: no such file".
Status check_regular_file(const std::string& path);

// The whole file as bytes: a regular file of at most max_bytes. Memory: the file's size.
Result<std::string> read_file_bounded(const std::string& path, std::uint64_t max_bytes);

// As read_file_bounded, and the text holds no NUL byte (a binary file given where text is
// expected; NULs also hang cv::FileStorage).
Result<std::string> read_text_file(const std::string& path, std::uint64_t max_bytes);

// a * b and a + b, or nullopt when the result does not fit std::size_t.
std::optional<std::size_t> checked_mul(std::size_t a, std::size_t b);
std::optional<std::size_t> checked_add(std::size_t a, std::size_t b);

// `v` as the integer type T when it is a whole number within T's range; nullopt for NaN,
// infinities, fractions and values out of range.
template <class T>
std::optional<T> integer_in_range(double v) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  if (!std::isfinite(v) || v != std::floor(v)) return std::nullopt;
  // Bounds in double: lowest() is a power of two (or 0) and exact; max() + 1 = 2^N is exact too,
  // where max() itself may round up to 2^N.
  constexpr double lo = static_cast<double>(std::numeric_limits<T>::lowest());
  constexpr double hi_exclusive = 2.0 * static_cast<double>(std::numeric_limits<T>::max() / 2 + 1);
  if (!(v >= lo && v < hi_exclusive)) return std::nullopt;
  return static_cast<T>(v);
}

// Runs a reader's body and turns any exception it lets out (std::bad_alloc, std::ios_base::failure,
// a parser's own) into an error naming the file: nothing escapes a reader.
template <class Body>
auto guard_reader(const std::string& path, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const std::exception& e) {
    return make_error(path + ": " + e.what());
  }
}

// Image formats a reader accepts (a mask), told apart by their magic bytes.
enum ImageFormat : unsigned {
  kImagePng = 1u,   // \x89PNG\r\n\x1a\n
  kImageJpeg = 2u,  // FF D8 FF
  kImagePnm = 4u,   // P1 ... P6 (PBM, PGM, PPM)
  kImageTiff = 8u,  // II*\0 or MM\0*
};

// Reads `path` (a regular file of at most kMaxDataFileBytes), checks it is one of `formats` by its
// magic bytes and that its header's width x height is at most kMaxImagePixels, then decodes it
// with cv::imdecode(cv_flags) into `out`. Any other file, or one OpenCV cannot decode, is an error
// naming the file; no exception escapes.
Status decode_image_file(const std::string& path, unsigned formats, int cv_flags, cv::Mat& out);

}  // namespace stepmap
