#include "stepmap/core/depth_image.h"

#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Decodes only `format` (PNG for Z-depth, TIFF for range), recognised by its magic bytes.
Result<cv::Mat> read_raw(const std::string& path, unsigned format) {
  cv::Mat m;
  STEPMAP_TRY(decode_image_file(path, format, cv::IMREAD_UNCHANGED, m));
  return m;
}
Result<DepthImage> read_depth_png16_unguarded(const std::string& path, double counts_per_metre) {
  if (!(counts_per_metre > 0)) return make_error(path + ": depth scale must be positive");
  auto m = read_raw(path, kImagePng);
  if (!m) return m.error();
  if (m->type() != CV_16UC1) {
    return make_error(path + ": a depth PNG must be single-channel 16-bit (this one has " +
                      std::to_string(m->channels()) + " channel(s) of " +
                      (m->depth() == CV_8U ? "8" : "other") + " bits)");
  }
  DepthImage depth(static_cast<std::uint32_t>(m->cols), static_cast<std::uint32_t>(m->rows));
  for (int y = 0; y < m->rows; ++y) {
    const auto* row = m->ptr<std::uint16_t>(y);
    for (int x = 0; x < m->cols; ++x) {
      depth.metres[static_cast<std::size_t>(y) * depth.width + static_cast<std::size_t>(x)] =
          row[x] == 0 ? kNaN : static_cast<float>(row[x] / counts_per_metre);
    }
  }
  return depth;
}

}  // namespace

Result<DepthImage> read_depth_png16(const std::string& path, double counts_per_metre) {
  // std::bad_alloc for the image (at most kMaxImagePixels) becomes an error naming the file.
  return guard_reader(path, [&] { return read_depth_png16_unguarded(path, counts_per_metre); });
}

static Status write_depth_png16_direct(const std::string& path, const DepthImage& depth,
                                       double counts_per_metre) {
  if (depth.metres.size() != std::size_t{depth.width} * depth.height || depth.width == 0) {
    return make_error(path + ": depth buffer does not match its size");
  }
  cv::Mat m(static_cast<int>(depth.height), static_cast<int>(depth.width), CV_16UC1);
  for (std::uint32_t y = 0; y < depth.height; ++y) {
    auto* row = m.ptr<std::uint16_t>(static_cast<int>(y));
    for (std::uint32_t x = 0; x < depth.width; ++x) {
      const float d = depth.at(x, y);
      const double counts = std::isfinite(d) && d > 0 ? std::round(d * counts_per_metre) : 0.0;
      if (counts > 65535) {
        return make_error(path + ": depth " + std::to_string(d) + " m at pixel (" +
                          std::to_string(x) + ", " + std::to_string(y) +
                          ") does not fit 16 bits at " + std::to_string(counts_per_metre) +
                          " counts per metre");
      }
      row[x] = static_cast<std::uint16_t>(counts);
    }
  }
  if (!cv::imwrite(path, m)) return make_error(path + ": cannot write");
  return ok_status();
}

Status write_depth_png16(const std::string& path, const DepthImage& depth,
                         double counts_per_metre) {
  return write_atomically(path, [&](const std::string& temporary) {
    return write_depth_png16_direct(temporary, depth, counts_per_metre);
  });
}

namespace {

Result<DepthImage> read_depth_tiff_unguarded(const std::string& path) {
  auto m = read_raw(path, kImageTiff);
  if (!m) return m.error();
  if (m->type() != CV_32FC1)
    return make_error(path + ": a range TIFF must be single-channel float32");
  DepthImage depth(static_cast<std::uint32_t>(m->cols), static_cast<std::uint32_t>(m->rows));
  for (int y = 0; y < m->rows; ++y) {
    const auto* row = m->ptr<float>(y);
    std::copy(row, row + m->cols, depth.metres.begin() + static_cast<std::ptrdiff_t>(y) * m->cols);
  }
  return depth;
}

}  // namespace

Result<DepthImage> read_depth_tiff(const std::string& path) {
  return guard_reader(path, [&] { return read_depth_tiff_unguarded(path); });
}

static Status write_depth_tiff_direct(const std::string& path, const DepthImage& depth) {
  if (depth.metres.size() != std::size_t{depth.width} * depth.height || depth.width == 0) {
    return make_error(path + ": depth buffer does not match its size");
  }
  const cv::Mat m(static_cast<int>(depth.height), static_cast<int>(depth.width), CV_32FC1,
                  const_cast<float*>(depth.metres.data()));
  if (!cv::imwrite(path, m)) return make_error(path + ": cannot write");
  return ok_status();
}

Status write_depth_tiff(const std::string& path, const DepthImage& depth) {
  return write_atomically(path, [&](const std::string& temporary) {
    return write_depth_tiff_direct(temporary, depth);
  });
}

}  // namespace stepmap
