// Images (core/file_checks.h: decode_image_file, with each format set and the OpenCV flags its
// readers use; core/image_io.h: read_image_rgb8; core/depth_image.h: read_depth_png16 and
// read_depth_tiff), all read from the same file. A format the set leaves out must be refused
// before any decoder sees it; one it names is decoded only within the pixel cap.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

#include "stepmap/core/depth_image.h"
#include "stepmap/core/file_checks.h"
#include "stepmap/core/image_io.h"
#include "stepmap/core/recording.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

namespace {

struct FormatSet {
  unsigned formats;
  int cv_flags;
};

// Each single format as it comes, then the sets the readers in core/ pass.
constexpr FormatSet kSets[] = {
    {stepmap::kImagePng, cv::IMREAD_UNCHANGED},
    {stepmap::kImageJpeg, cv::IMREAD_UNCHANGED},
    {stepmap::kImagePnm, cv::IMREAD_UNCHANGED},
    {stepmap::kImageTiff, cv::IMREAD_UNCHANGED},
    {stepmap::kImagePnm | stepmap::kImagePng, cv::IMREAD_GRAYSCALE},  // occupancy maps
    {stepmap::kImagePng | stepmap::kImageJpeg | stepmap::kImagePnm | stepmap::kImageTiff,
     cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR},
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fuzz = stepmap::fuzz;
  const std::string path = fuzz::write_input("image", data, size);
  for (const FormatSet& set : kSets) {
    cv::Mat image;
    fuzz::consume(stepmap::decode_image_file(path, set.formats, set.cv_flags, image));
  }
  fuzz::consume(stepmap::read_image_rgb8(path));  // colour frames
  fuzz::consume(stepmap::read_depth_png16(path, stepmap::kTumDepthCountsPerMetre));  // Z-depth
  fuzz::consume(stepmap::read_depth_tiff(path));  // ToF range, offset masks
  return 0;
}
