#include "stepmap/kernels/body_boxes.h"

namespace stepmap::kernels {

std::vector<layouts::BodyBoxGpu> pack_body_boxes(std::span<const BodyBox> body, float margin) {
  std::vector<layouts::BodyBoxGpu> out;
  for (const BodyBox& b : body) {
    const Eigen::Matrix4d m = b.T_world_box.inverse().matrix();
    const auto row = [&](int r) {
      return layouts::vec4{static_cast<float>(m(r, 0)), static_cast<float>(m(r, 1)),
                           static_cast<float>(m(r, 2)), static_cast<float>(m(r, 3))};
    };
    out.push_back(
        {row(0),
         row(1),
         row(2),
         {static_cast<float>(b.size.x() / 2) + margin, static_cast<float>(b.size.y() / 2) + margin,
          static_cast<float>(b.size.z() / 2) + margin, 0.0f}});
  }
  return out;
}

}  // namespace stepmap::kernels
