#pragma once
// `stepmap demo` until the closed-loop demo exists: a camera carried along a walking path over
// the lab floor, every frame warped onto the floor grid, the mosaic written as PNG and scored
// against the floor's true colours.
#include <cstdint>
#include <string>

namespace stepmap::apps {

struct WarpDemoOptions {
  std::string out_dir = "stepmap-demo";
  std::string backend = "vulkan";  // vulkan | reference
  std::string device;              // --device selector
  std::string grid = "-2,-2,4,4,0.01";
  std::uint32_t frames = 16;
  bool validate = false;
};

int run_warp_demo(const WarpDemoOptions& options);

}  // namespace stepmap::apps
