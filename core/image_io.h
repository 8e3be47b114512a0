#pragma once
// Image files: PNG (and anything else OpenCV's imgcodecs reads) to and from RGB8 in memory.
#include <string>

#include "base/result.h"
#include "core/image.h"

namespace stepmap {

Result<ImageRGB8> read_image_rgb8(const std::string& path);
Status write_png(const std::string& path, const ImageRGB8& image);

}  // namespace stepmap
