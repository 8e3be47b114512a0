#pragma once
// Image files to and from RGB8 in memory: PNG, JPEG or PPM/PGM read (recognised by their magic
// bytes; nothing else reaches a decoder), PNG written.
#include <string>

#include "stepmap/base/result.h"
#include "stepmap/core/image.h"

namespace stepmap {

Result<ImageRGB8> read_image_rgb8(const std::string& path);
Status write_png(const std::string& path, const ImageRGB8& image);

}  // namespace stepmap
