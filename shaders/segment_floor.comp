#version 450
// Colour segmentation of the floor mosaic (paper 000, section III-C): each seen cell's colour in
// YUV (BT.601 in OpenCV's 8-bit fixed point, exactly core/colour_classes.h's rgb_to_yuv) against
// the colour classes' boxes; the first class that holds it makes the cell an obstacle of that
// class, otherwise it is floor. Cells under the robot's own feet and legs (its boxes projected
// on the floor) are floor whatever their colour. Same meaning as reference/camera_path.cpp.
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"
#include "layouts/depth_points.h"

layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = 0) readonly buffer Colours { uint rgba[]; };
layout(std430, set = 0, binding = 1) readonly buffer LastSeen { uint last_seen[]; };
layout(std430, set = 0, binding = 2) readonly buffer Classes { ColourClassGpu classes[]; };
layout(std430, set = 0, binding = 3) readonly buffer Boxes { BodyBoxGpu boxes[]; };
layout(std430, set = 0, binding = 4) writeonly buffer Segment { uint segment[]; };

layout(push_constant) uniform Push { SegmentFloorPush p; };

uvec3 yuv(uint c) {
  const int r = int(c & 0xFFu), g = int((c >> 8) & 0xFFu), b = int((c >> 16) & 0xFFu);
  const int y = (4899 * r + 9617 * g + 1868 * b + (1 << 13)) >> 14;
  const int u = ((b - y) * 8061 + (128 << 14) + (1 << 13)) >> 14;
  const int v = ((r - y) * 14369 + (128 << 14) + (1 << 13)) >> 14;
  return uvec3(clamp(ivec3(y, u, v), 0, 255));
}

// Whether the floor point xy lies under one of the robot's boxes: inside its x-y extent (the
// boxes stand upright, so the rows' z terms are left out: the box's footprint on the floor).
bool under_robot(vec2 xy) {
  for (uint k = 0u; k < p.body.x; ++k) {
    const float lx = dot(boxes[k].box_row0.xy, xy) + boxes[k].box_row0.w;
    const float ly = dot(boxes[k].box_row1.xy, xy) + boxes[k].box_row1.w;
    if (abs(lx) < boxes[k].half_size.x && abs(ly) < boxes[k].half_size.y) return true;
  }
  return false;
}

void main() {
  const uvec2 cell = gl_GlobalInvocationID.xy;
  if (cell.x >= p.size.x || cell.y >= p.size.y) return;
  const uint m = cell.y * p.size.z + cell.x;  // mosaic layers are row-padded
  const uint out_index = cell.y * p.size.x + cell.x;
  if (last_seen[m] == 0xFFFFFFFFu) {
    segment[out_index] = STEPMAP_SEGMENT_UNSEEN;
    return;
  }
  uint value = STEPMAP_SEGMENT_FLOOR;
  const uvec3 c = yuv(rgba[m]);
  for (uint k = 0u; k < p.size.w; ++k) {
    const uint lo = classes[k].bounds.x, hi = classes[k].bounds.y;
    const uvec3 l = uvec3(lo & 0xFFu, (lo >> 8) & 0xFFu, (lo >> 16) & 0xFFu);
    const uvec3 h = uvec3(hi & 0xFFu, (hi >> 8) & 0xFFu, (hi >> 16) & 0xFFu);
    if (all(greaterThanEqual(c, l)) && all(lessThanEqual(c, h))) {
      value = STEPMAP_SEGMENT_CLASS0 + k;
      break;
    }
  }
  if (value != STEPMAP_SEGMENT_FLOOR && p.body.x > 0u) {
    const vec2 xy = vec2(p.grid.x + (float(cell.x) + 0.5) * p.grid.z,
                         p.grid.y + (float(cell.y) + 0.5) * p.grid.z);
    if (under_robot(xy)) value = STEPMAP_SEGMENT_FLOOR;
  }
  segment[out_index] = value;
}
