#version 450
// Colour segmentation of the floor mosaic (paper 000, section III-C): each seen cell's colour in
// YUV (BT.601 in OpenCV's 8-bit fixed point, exactly core/colour_classes.h's rgb_to_yuv) against
// the colour classes' boxes; the first class that holds it makes the cell an obstacle of that
// class, otherwise it is floor. Cells under the robot's own feet and legs (its boxes projected
// on the floor) are floor whatever their colour. Same meaning as reference/camera_path.cpp's
// segment_floor. It also writes two layers packed 32 cells a word (bit b of word w in a row is
// cell 32 w + b, bits past the grid's width 0): the obstacle mask that reference/camera_path.cpp's
// open_obstacles starts from (obstacle = a colour class), and the seen cells (segment value not
// unseen), which occupancy_from_mask.comp reads instead of the segment layer.
//
// One invocation takes one mask word: 32 cells of a row, read four at a time (the mosaic's rows
// are padded to a multiple of 4 cells), and writes the word whole, so no pass of its own packs
// the mask.
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"
#include "layouts/depth_points.h"

layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = 0) readonly buffer Colours { uvec4 rgba4[]; };
layout(std430, set = 0, binding = 1) readonly buffer LastSeen { uvec4 last_seen4[]; };
layout(std430, set = 0, binding = 2) readonly buffer Boxes { BodyBoxGpu boxes[]; };
layout(std430, set = 0, binding = 3) writeonly buffer Segment { uint segment[]; };
layout(std430, set = 0, binding = 4) writeonly buffer Mask { uint mask[]; };
layout(std430, set = 0, binding = 5) writeonly buffer Seen { uint seen_bits[]; };
layout(std430, set = 0, binding = 6) readonly buffer ClassTable { uint class_table[]; };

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

// The segment value of a seen cell of colour `rgba` at column x of row y. The class test is three
// table lookups, whatever the number of classes: a loop over the classes' bounds was 80 % of
// this kernel's time on llvmpipe, even unrolled and without branches.
uint classify(uint rgba, uint x, uint y) {
  const uvec3 c = yuv(rgba);
  const uint held = class_table[c.x] & (class_table[c.y] >> 8u) & (class_table[c.z] >> 16u) & 0xFFu;
  uint value = held == 0u ? STEPMAP_SEGMENT_FLOOR : STEPMAP_SEGMENT_CLASS0 + uint(findLSB(held));
  if (value != STEPMAP_SEGMENT_FLOOR && p.body.x > 0u) {
    const vec2 xy =
        vec2(p.grid.x + (float(x) + 0.5) * p.grid.z, p.grid.y + (float(y) + 0.5) * p.grid.z);
    if (under_robot(xy)) value = STEPMAP_SEGMENT_FLOOR;
  }
  return value;
}

// One cell of the word: its segment value, and its bits in the word's obstacle and seen layers
// (`bit` is its place in the word).
void segment_cell(uint colour, uint last, uint x, uint y, uint bit, inout uint obstacle_bits,
                  inout uint seen_here) {
  if (x >= p.size.x) return;
  const uint value = last == 0xFFFFFFFFu ? STEPMAP_SEGMENT_UNSEEN : classify(colour, x, y);
  segment[y * p.size.x + x] = value;
  if (value >= STEPMAP_SEGMENT_CLASS0) obstacle_bits |= 1u << bit;
  if (value != STEPMAP_SEGMENT_UNSEEN) seen_here |= 1u << bit;
}

void main() {
  const uint word = gl_GlobalInvocationID.x;
  const uint y = gl_GlobalInvocationID.y;
  const uint w = p.size.x, words = p.body.y;
  if (word >= words || y >= p.size.y) return;
  const uint x0 = word * 32u;
  // Groups of four that start inside the row end inside its padding: the pitch is a multiple of
  // 4 at least as large as the width.
  const uint groups = min(8u, (w - x0 + 3u) / 4u);
  uint obstacle_bits = 0u, seen_here = 0u;
  for (uint g = 0u; g < groups; ++g) {
    const uint x = x0 + 4u * g;
    const uint m4 = (y * p.size.z + x) / 4u;
    const uvec4 colours = rgba4[m4];
    const uvec4 last = last_seen4[m4];
    // The four cells spelt out: a vector indexed by a loop counter is spilt to memory.
    segment_cell(colours.x, last.x, x, y, 4u * g, obstacle_bits, seen_here);
    segment_cell(colours.y, last.y, x + 1u, y, 4u * g + 1u, obstacle_bits, seen_here);
    segment_cell(colours.z, last.z, x + 2u, y, 4u * g + 2u, obstacle_bits, seen_here);
    segment_cell(colours.w, last.w, x + 3u, y, 4u * g + 3u, obstacle_bits, seen_here);
  }
  mask[y * words + word] = obstacle_bits;
  seen_bits[y * words + word] = seen_here;
}
