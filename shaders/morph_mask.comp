#version 450
// One half of the opening of the obstacle mask (paper 000, section III-C: erosion removes specks
// of noise, dilation restores the obstacles' extent) with a rectangular structuring element, on a
// mask packed 32 cells to a word (bit b of word w in a row is cell 32 w + b; segment_floor.comp
// packs it): the minimum (erode) or maximum (dilate) over the whole rectangle, anchored at
// size / 2 on each axis as OpenCV anchors it, in one pass: along x by shifts of the word and its
// neighbours, along y over whole words of the rows around. Cells outside the grid are left out of
// the window, as OpenCV's default border does (they neither erode nor dilate); bits past the
// grid's width are written 0. Same meaning as reference/morph_mask.cpp's open_obstacles.
//
// One pass for both axes, not one per axis: on llvmpipe a dispatch and its barrier cost about
// what the pass's own loads do on a 400 x 400 grid.
//
// The dilation can also write the occupancy grid when it is the mosaic's own grid (the cover of
// occupancy_from_mask.comp is then the identity): occupied (100) where the opened mask is set,
// free (0) where seen, unknown (255) elsewhere, a byte a cell and 32 bytes per mask word of a
// row, which saves that kernel's dispatch and its reads.
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"

layout(local_size_x_id = STEPMAP_MORPH_MASK_CONST_GROUP_X, local_size_y_id = STEPMAP_MORPH_MASK_CONST_GROUP_Y, local_size_z = 1) in;

layout(std430, set = 0, binding = STEPMAP_MORPH_MASK_BINDING_SOURCE) readonly buffer Source { uint source[]; };
layout(std430, set = 0, binding = STEPMAP_MORPH_MASK_BINDING_DESTINATION) writeonly buffer Destination { uint destination[]; };
layout(std430, set = 0, binding = STEPMAP_MORPH_MASK_BINDING_SEEN) readonly buffer Seen { uint seen_bits[]; };
layout(std430, set = 0, binding = STEPMAP_MORPH_MASK_BINDING_OCCUPANCY) writeonly buffer Occupancy { uvec4 occupancy4[]; };

layout(push_constant) uniform Push { MorphMaskPush p; };

// The bits of word `word` that are cells of the grid.
uint valid_bits(uint word) {
  const uint cells = min(32u, p.size.x - min(p.size.x, word * 32u));
  return cells >= 32u ? 0xFFFFFFFFu : (1u << cells) - 1u;
}

// Four cells' occupancy bytes from bits `first` .. `first` + 3 of the opened and seen words.
uint occupancy_bytes(uint opened, uint seen, uint first) {
  uint bytes = 0u;
  for (uint c = 0u; c < 4u; ++c) {
    const uint bit = 1u << (first + c);
    const uint value = (opened & bit) != 0u ? 100u : ((seen & bit) != 0u ? 0u : 255u);
    bytes |= value << (8u * c);
  }
  return bytes;
}

void main() {
  const uint word = gl_GlobalInvocationID.x;
  const uint y = gl_GlobalInvocationID.y;
  const uint h = p.size.y, words = p.rows.x;
  if (word >= words || y >= h) return;
  const bool dilate = p.size.w != 0u;
  const uint neutral = dilate ? 0u : 0xFFFFFFFFu;
  const int anchor_x = int(p.size.z / 2u), anchor_y = int(p.rows.y / 2u);
  const int first_x = -anchor_x, last_x = int(p.size.z) - 1 - anchor_x;  // within -31 .. 31
  const int first_y = max(-anchor_y, -int(y));
  const int last_y = min(int(p.rows.y) - 1 - anchor_y, int(h) - 1 - int(y));
  // The word's neighbours hold whole words of the grid, except the last word of a row, whose
  // bits past the width are made neutral.
  const uint valid = valid_bits(word);
  const uint next_valid = word + 1u < words ? valid_bits(word + 1u) : 0u;
  uint result = neutral;
  for (int dy = first_y; dy <= last_y; ++dy) {  // rows outside the grid: left out
    const uint row = uint(int(y) + dy) * words + word;
    uint cur = source[row];
    cur = dilate ? (cur & valid) : (cur | ~valid);
    uint prev = neutral, next = neutral;
    if (word > 0u) prev = source[row - 1u];
    if (word + 1u < words) {
      next = source[row + 1u];
      next = dilate ? (next & next_valid) : (next | ~next_valid);
    }
    for (int d = first_x; d <= last_x; ++d) {
      // Bit b of `shifted` is cell 32 word + b + d.
      uint shifted = cur;
      if (d > 0) shifted = (cur >> uint(d)) | (next << uint(32 - d));
      if (d < 0) shifted = (cur << uint(-d)) | (prev >> uint(32 + d));
      result = dilate ? (result | shifted) : (result & shifted);
    }
  }
  result &= valid;
  const uint out_index = y * words + word;
  destination[out_index] = result;
  if (dilate && p.rows.z != 0u) {
    const uint seen = seen_bits[out_index] & valid;
    occupancy4[2u * out_index] =
        uvec4(occupancy_bytes(result, seen, 0u), occupancy_bytes(result, seen, 4u),
              occupancy_bytes(result, seen, 8u), occupancy_bytes(result, seen, 12u));
    occupancy4[2u * out_index + 1u] =
        uvec4(occupancy_bytes(result, seen, 16u), occupancy_bytes(result, seen, 20u),
              occupancy_bytes(result, seen, 24u), occupancy_bytes(result, seen, 28u));
  }
}
