#include "stepmap/core/image_io.h"

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap {

Result<ImageRGB8> read_image_rgb8(const std::string& path) {
  // Colour frames are PNG (DESIGN.md); JPEG and PPM/PGM come from cameras and tools. Nothing else
  // reaches a decoder (a DICOM file given as an image would go to GDCM).
  cv::Mat bgr;
  STEPMAP_TRY(decode_image_file(path, kImagePng | kImageJpeg | kImagePnm, cv::IMREAD_COLOR, bgr));
  if (bgr.depth() != CV_8U) return make_error(path + ": not an 8-bit image");
  try {
    ImageRGB8 image(static_cast<std::uint32_t>(bgr.cols), static_cast<std::uint32_t>(bgr.rows));
    cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, image.pixels.data());
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);  // writes into image.pixels (same size and type)
    return image;
  } catch (const std::exception& e) {  // cv::Exception, std::bad_alloc
    return make_error(path + ": " + e.what());
  }
}

static Status write_png_direct(const std::string& path, const ImageRGB8& image) {
  if (image.pixels.size() != std::size_t{image.width} * image.height * 3 || image.width == 0) {
    return make_error(path + ": image buffer does not match its size");
  }
  cv::Mat rgb(static_cast<int>(image.height), static_cast<int>(image.width), CV_8UC3,
              const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bool written = false;
  try {
    written = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    return make_error(path + ": cannot write PNG: " + e.what());
  }
  if (!written) return make_error(path + ": cannot write PNG (is the folder writable?)");
  return ok_status();
}

Status write_png(const std::string& path, const ImageRGB8& image) {
  return write_atomically(
      path, [&](const std::string& temporary) { return write_png_direct(temporary, image); });
}

}  // namespace stepmap
