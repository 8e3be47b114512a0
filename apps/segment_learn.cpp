// `stepmap segment learn`: colour classes from labelled sample images.
#include "stepmap/apps/map_camera.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/image_io.h"

namespace stepmap::apps {

int run_segment_learn(const SegmentLearnOptions& o) {
  if (o.samples.empty()) {
    spdlog::error("segment learn: give at least one --sample IMAGE:MASK:NAME");
    return kExitUsage;
  }
  std::map<std::string, std::vector<std::array<std::uint8_t, 3>>> pixels;
  std::vector<std::string> order;
  for (const std::string& spec : o.samples) {
    const auto a = spec.find(':'), b = spec.rfind(':');
    if (a == std::string::npos || a == b) {
      spdlog::error("segment learn: --sample '{}' is not IMAGE:MASK:NAME", spec);
      return kExitUsage;
    }
    const std::string image_path = spec.substr(0, a), mask_path = spec.substr(a + 1, b - a - 1);
    const std::string name = spec.substr(b + 1);
    // A class name is a word: it is written into YAML unquoted and shown in legends.
    const bool word = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
    if (!word) {
      spdlog::error(
          "segment learn: --sample '{}': the class name '{}' must be letters, digits, "
          "'_' or '-'",
          spec, name);
      return kExitUsage;
    }
    auto image = read_image_rgb8(image_path);
    const cv::Mat mask = cv::imread(mask_path, cv::IMREAD_GRAYSCALE);
    if (!image || mask.empty()) {
      spdlog::error("segment learn: {}", !image ? image.message() : "cannot read " + mask_path);
      return kExitUsage;
    }
    if (static_cast<std::uint32_t>(mask.cols) != image->width ||
        static_cast<std::uint32_t>(mask.rows) != image->height) {
      spdlog::error("segment learn: {} is {}x{}, its image {}x{}", mask_path, mask.cols, mask.rows,
                    image->width, image->height);
      return kExitUsage;
    }
    if (!pixels.count(name)) order.push_back(name);
    auto& list = pixels[name];
    for (std::uint32_t v = 0; v < image->height; ++v) {
      for (std::uint32_t u = 0; u < image->width; ++u) {
        if (mask.at<std::uint8_t>(static_cast<int>(v), static_cast<int>(u)) == 0) continue;
        const std::uint8_t* p = image->at(u, v);
        list.push_back({p[0], p[1], p[2]});
      }
    }
  }
  if (order.size() > kMaxColourClasses) {
    spdlog::error("segment learn: {} classes (at most {})", order.size(), kMaxColourClasses);
    return kExitUsage;
  }
  LearnOptions learn;
  learn.trim = o.trim;
  learn.margin = o.margin;
  std::vector<ColourClass> classes;
  for (const std::string& name : order) {
    auto c = learn_colour_class(name, pixels[name], learn);
    if (!c) {
      spdlog::error("segment learn: {}", c.message());
      return kExitUsage;
    }
    std::printf("%s: %zu samples, Y %d..%d U %d..%d V %d..%d\n", name.c_str(), pixels[name].size(),
                c->lo[0], c->hi[0], c->lo[1], c->hi[1], c->lo[2], c->hi[2]);
    classes.push_back(*c);
  }
  if (auto ok = write_colour_classes(o.out, classes); !ok) {
    spdlog::error("{}", ok.message());
    return kExitEnvironment;
  }
  std::printf("wrote %s\n", o.out.c_str());
  return kExitOk;
}

}  // namespace stepmap::apps
