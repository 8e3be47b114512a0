#version 450
// Colour segmentation of the floor mosaic (paper 000, section III-C): the first colour class
// whose YUV box holds a seen cell's colour makes it an obstacle of that class, otherwise it is
// floor. Cells under the robot's own feet and legs (its boxes projected on the floor) are floor
// whatever their colour. Same meaning as reference/segment_floor.cpp.
//
// The colour test itself is done by the warp as it writes each cell (warp_ground.comp's class
// layer: a byte a cell, unseen, floor or 2 + the first class), because the colour is in registers
// there. Reading the colour and last-seen words back here, and converting each colour to YUV, was
// this kernel's whole cost: on llvmpipe every read is a per-lane gather, and a byte a cell is an
// eighth of the reads. What is left here is the robot's footprint and the packing.
//
// It writes the segment layer (a byte a cell) and two layers packed 32 cells a word (bit b of
// word w in a row is cell 32 w + b, bits past the grid's width 0): the obstacle mask that
// reference/morph_mask.cpp's open_obstacles starts from (obstacle = a colour class), and the
// seen cells (segment value not unseen), which the occupancy reads instead of the segment layer.
//
// One invocation takes one mask word: 32 cells of a row (two texels of the class layer), and
// writes the word whole, so no pass of its own packs the mask, and the 32 cells' segment bytes.
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"
#include "layouts/depth_points.h"

layout(local_size_x_id = STEPMAP_SEGMENT_FLOOR_CONST_GROUP_X, local_size_y_id = STEPMAP_SEGMENT_FLOOR_CONST_GROUP_Y, local_size_z = 1) in;

// The mosaic's class layer, 16 cells a texel (rows of 32 cells per mask word: two texels).
layout(set = 0, binding = STEPMAP_SEGMENT_FLOOR_BINDING_CLASS_LAYER) uniform usamplerBuffer class_layer;
layout(std430, set = 0, binding = STEPMAP_SEGMENT_FLOOR_BINDING_BOXES) readonly buffer Boxes { BodyBoxGpu boxes[]; };
// The segment layer, laid out as the class layer: a byte a cell, 32 bytes per mask word of a
// row, bytes past the grid's width unseen (0).
layout(std430, set = 0, binding = STEPMAP_SEGMENT_FLOOR_BINDING_SEGMENT) writeonly buffer Segment { uvec4 segment4[]; };
layout(std430, set = 0, binding = STEPMAP_SEGMENT_FLOOR_BINDING_MASK) writeonly buffer Mask { uint mask[]; };
layout(std430, set = 0, binding = STEPMAP_SEGMENT_FLOOR_BINDING_SEEN) writeonly buffer Seen { uint seen_bits[]; };

layout(push_constant) uniform Push { SegmentFloorPush p; };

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

// Bit 0 of each byte of `v` set where that byte (a class value, at most 9: 4 bits) has any of
// the bits `bits` set.
uint bytes_with(uint v, uint bits) {
  const uint t = v & (bits * 0x01010101u);
  return (t | (t >> 1u) | (t >> 2u) | (t >> 3u)) & 0x01010101u;
}

// Bits 0, 8, 16 and 24 of `v` as bits 0 .. 3 (one multiply: the four land on bits 28 .. 31, the
// cross terms below them or past bit 31).
uint gather_byte_bits(uint v) { return (v * 0x10204080u) >> 28u; }

// Four cells x .. x + 3 of row y, their class values the bytes of `classes`: their segment
// values as bytes, and their bits (from `bit`) in the word's obstacle and seen layers. Cells past
// the grid's width are unseen, whatever the class layer holds there.
uint segment_quad(uint classes, uint x, uint y, uint bit, inout uint obstacle_bits,
                  inout uint seen_here) {
  const uint cells = min(4u, p.size.x - min(p.size.x, x));
  uint values = cells >= 4u ? classes : classes & ((1u << (8u * cells)) - 1u);
  if (p.body.x > 0u) {  // the same for every invocation: a branch, not a mask
    for (uint c = 0u; c < 4u; ++c) {
      if (((values >> (8u * c)) & 0xFFu) < STEPMAP_SEGMENT_CLASS0) continue;
      const vec2 xy = vec2(p.grid.x + (float(x + c) + 0.5) * p.grid.z,
                           p.grid.y + (float(y) + 0.5) * p.grid.z);
      if (under_robot(xy)) {
        values = (values & ~(0xFFu << (8u * c))) | (STEPMAP_SEGMENT_FLOOR << (8u * c));
      }
    }
  }
  // Class values are 0 (unseen), 1 (floor) and 2 + k: an obstacle has a bit above bit 0 set.
  obstacle_bits |= gather_byte_bits(bytes_with(values, 0x0Eu)) << bit;
  seen_here |= gather_byte_bits(bytes_with(values, 0x0Fu)) << bit;
  return values;
}

void main() {
  const uint word = gl_GlobalInvocationID.x;
  const uint y = gl_GlobalInvocationID.y;
  const uint words = p.body.y;
  if (word >= words || y >= p.size.y) return;
  const uint x0 = word * 32u;
  const uint out_word = y * words + word;
  const uvec4 low = texelFetch(class_layer, int(2u * out_word));
  const uvec4 high = texelFetch(class_layer, int(2u * out_word + 1u));
  uint obstacle_bits = 0u, seen_here = 0u;
  // The eight quads spelt out, each into its own component: a vector indexed by a loop counter
  // is spilt to memory.
  uvec4 seg_low, seg_high;
  seg_low.x = segment_quad(low.x, x0, y, 0u, obstacle_bits, seen_here);
  seg_low.y = segment_quad(low.y, x0 + 4u, y, 4u, obstacle_bits, seen_here);
  seg_low.z = segment_quad(low.z, x0 + 8u, y, 8u, obstacle_bits, seen_here);
  seg_low.w = segment_quad(low.w, x0 + 12u, y, 12u, obstacle_bits, seen_here);
  seg_high.x = segment_quad(high.x, x0 + 16u, y, 16u, obstacle_bits, seen_here);
  seg_high.y = segment_quad(high.y, x0 + 20u, y, 20u, obstacle_bits, seen_here);
  seg_high.z = segment_quad(high.z, x0 + 24u, y, 24u, obstacle_bits, seen_here);
  seg_high.w = segment_quad(high.w, x0 + 28u, y, 28u, obstacle_bits, seen_here);
  segment4[2u * out_word] = seg_low;
  segment4[2u * out_word + 1u] = seg_high;
  mask[out_word] = obstacle_bits;
  seen_bits[out_word] = seen_here;
}
