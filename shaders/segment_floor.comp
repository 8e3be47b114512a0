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
// the mask, and the 32 cells' segment bytes.
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"
#include "layouts/depth_points.h"

layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;

// The mosaic's colour and last-seen layers, four cells a texel, and the class table, a word a
// texel, read as texel buffers (texelFetch is a SIMD gather on llvmpipe; a storage-buffer load
// there is a loop over the lanes, though measured here the two cost the same).
layout(set = 0, binding = 0) uniform usamplerBuffer rgba4;
layout(set = 0, binding = 1) uniform usamplerBuffer last_seen4;
layout(std430, set = 0, binding = 2) readonly buffer Boxes { BodyBoxGpu boxes[]; };
// The segment layer, a byte a cell, 32 cells (two texels) for each mask word: a row is 32 bytes
// per mask word, bytes past the grid's width unseen (0). Two 16-byte stores for 32 cells, and a
// quarter of the bytes to download.
layout(std430, set = 0, binding = 3) writeonly buffer Segment { uvec4 segment4[]; };
layout(std430, set = 0, binding = 4) writeonly buffer Mask { uint mask[]; };
layout(std430, set = 0, binding = 5) writeonly buffer Seen { uint seen_bits[]; };
layout(set = 0, binding = 6) uniform usamplerBuffer class_table;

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
// this kernel's time on llvmpipe, even unrolled and without branches, and so was the same test
// as arithmetic on the packed colour against bounds in push constants (10-bit fields with guard
// bits: 1.5 against 1.0 ms at 400 x 400 cells and 5 classes).
uint classify(uint rgba, uint x, uint y) {
  const uvec3 c = yuv(rgba);
  const uint held = texelFetch(class_table, int(c.x)).r & (texelFetch(class_table, int(c.y)).r >> 8u) &
                    (texelFetch(class_table, int(c.z)).r >> 16u) & 0xFFu;
  uint value = held == 0u ? STEPMAP_SEGMENT_FLOOR : STEPMAP_SEGMENT_CLASS0 + uint(findLSB(held));
  if (value != STEPMAP_SEGMENT_FLOOR && p.body.x > 0u) {
    const vec2 xy =
        vec2(p.grid.x + (float(x) + 0.5) * p.grid.z, p.grid.y + (float(y) + 0.5) * p.grid.z);
    if (under_robot(xy)) value = STEPMAP_SEGMENT_FLOOR;
  }
  return value;
}

// One cell of the word: its segment value (unseen past the grid's width), and its bits in the
// word's obstacle and seen layers (`bit` is its place in the word).
uint segment_cell(uint colour, uint last, uint x, uint y, uint bit, inout uint obstacle_bits,
                  inout uint seen_here) {
  if (x >= p.size.x) return STEPMAP_SEGMENT_UNSEEN;
  const uint value = last == 0xFFFFFFFFu ? STEPMAP_SEGMENT_UNSEEN : classify(colour, x, y);
  if (value >= STEPMAP_SEGMENT_CLASS0) obstacle_bits |= 1u << bit;
  if (value != STEPMAP_SEGMENT_UNSEEN) seen_here |= 1u << bit;
  return value;
}

// Cells x0 + 4 g .. x0 + 4 g + 3 of row y: their four segment values as bytes, lowest first.
// Groups that start inside the row end inside its padding (the mosaic's pitch is a multiple of 4
// at least as large as the width); groups past it are not read.
uint segment_group(uint x0, uint y, uint g, inout uint obstacle_bits, inout uint seen_here) {
  const uint x = x0 + 4u * g;
  if (x >= p.size.x) return 0u;
  const uint m4 = (y * p.size.z + x) / 4u;
  const uvec4 colours = texelFetch(rgba4, int(m4));
  const uvec4 last = texelFetch(last_seen4, int(m4));
  const uint b = 4u * g;
  return segment_cell(colours.x, last.x, x, y, b, obstacle_bits, seen_here) |
         (segment_cell(colours.y, last.y, x + 1u, y, b + 1u, obstacle_bits, seen_here) << 8u) |
         (segment_cell(colours.z, last.z, x + 2u, y, b + 2u, obstacle_bits, seen_here) << 16u) |
         (segment_cell(colours.w, last.w, x + 3u, y, b + 3u, obstacle_bits, seen_here) << 24u);
}

void main() {
  const uint word = gl_GlobalInvocationID.x;
  const uint y = gl_GlobalInvocationID.y;
  const uint words = p.body.y;
  if (word >= words || y >= p.size.y) return;
  const uint x0 = word * 32u;
  uint obstacle_bits = 0u, seen_here = 0u;
  // The eight groups spelt out, each into its own component: a vector indexed by a loop counter
  // is spilt to memory.
  uvec4 low, high;
  low.x = segment_group(x0, y, 0u, obstacle_bits, seen_here);
  low.y = segment_group(x0, y, 1u, obstacle_bits, seen_here);
  low.z = segment_group(x0, y, 2u, obstacle_bits, seen_here);
  low.w = segment_group(x0, y, 3u, obstacle_bits, seen_here);
  high.x = segment_group(x0, y, 4u, obstacle_bits, seen_here);
  high.y = segment_group(x0, y, 5u, obstacle_bits, seen_here);
  high.z = segment_group(x0, y, 6u, obstacle_bits, seen_here);
  high.w = segment_group(x0, y, 7u, obstacle_bits, seen_here);
  const uint out_word = y * words + word;
  segment4[2u * out_word] = low;
  segment4[2u * out_word + 1u] = high;
  mask[out_word] = obstacle_bits;
  seen_bits[out_word] = seen_here;
}
