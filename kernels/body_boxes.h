#pragma once
// The robot's own boxes as the kernels read them (shaders/layouts/depth_points.h, BodyBoxGpu):
// the depth points' body filter, the warp's occluders and the segmentation's footprint.
#include <cstdint>
#include <span>
#include <vector>

#include "stepmap/core/robot_body.h"
#include "stepmap/shaders/layouts/depth_points.h"

namespace stepmap::kernels {

inline constexpr std::uint32_t kMaxBodyBoxes = 32;

// The boxes as the shader reads them (world-to-box rows, half extents plus the margin).
std::vector<layouts::BodyBoxGpu> pack_body_boxes(std::span<const BodyBox> body, float margin);

}  // namespace stepmap::kernels
