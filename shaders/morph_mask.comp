#version 450
// The opening of the obstacle mask (paper 000, section III-C: erosion removes specks of noise,
// dilation restores the obstacles' extent) with a rectangular structuring element, on a mask
// packed 32 cells to a word (bit b of word w in a row is cell 32 w + b; segment_floor.comp packs
// it): four separable passes take the minimum (erode) or maximum (dilate) over `size` cells along
// x (shifts of the word and its neighbours) or y (whole words of the rows around), anchored at
// size / 2 as OpenCV anchors it. Cells outside
// the grid are left out of the window, as OpenCV's default border does (they neither erode nor
// dilate); bits past the grid's width are written 0. Same meaning as reference/camera_path.cpp.
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"

layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = 0) readonly buffer Source { uint source[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Destination { uint destination[]; };

layout(push_constant) uniform Push { MorphMaskPush p; };

// The bits of word `word` that are cells of the grid.
uint valid_bits(uint word) {
  const uint cells = min(32u, p.size.x - min(p.size.x, word * 32u));
  return cells >= 32u ? 0xFFFFFFFFu : (1u << cells) - 1u;
}

void main() {
  const uint word = gl_GlobalInvocationID.x;
  const uint y = gl_GlobalInvocationID.y;
  const uint h = p.size.y, words = p.rows.x;
  if (word >= words || y >= h) return;
  const uint out_index = y * words + word;
  const bool along_x = (p.size.w & 1u) == 0u;
  const bool dilate = p.size.w >= 2u;
  const uint neutral = dilate ? 0u : 0xFFFFFFFFu;
  const int anchor = int(p.size.z / 2u);
  const int first = -anchor, last = int(p.size.z) - 1 - anchor;  // within -31 .. 31
  uint result = neutral;
  if (along_x) {
    // The word and its neighbours, with the bits outside the grid neutral.
    const uint valid = valid_bits(word);
    uint cur = source[out_index];
    cur = dilate ? (cur & valid) : (cur | ~valid);
    uint prev = neutral, next = neutral;
    if (word > 0u) prev = source[out_index - 1u];  // always whole words of the grid
    if (word + 1u < words) {
      const uint next_valid = valid_bits(word + 1u);
      next = source[out_index + 1u];
      next = dilate ? (next & next_valid) : (next | ~next_valid);
    }
    for (int d = first; d <= last; ++d) {
      // Bit b of `shifted` is cell 32 word + b + d.
      uint shifted = cur;
      if (d > 0) shifted = (cur >> uint(d)) | (next << uint(32 - d));
      if (d < 0) shifted = (cur << uint(-d)) | (prev >> uint(32 + d));
      result = dilate ? (result | shifted) : (result & shifted);
    }
  } else {
    for (int d = first; d <= last; ++d) {
      const int yy = int(y) + d;
      if (yy < 0 || yy >= int(h)) continue;  // outside the grid: neither erodes nor dilates
      const uint v = source[uint(yy) * words + word];
      result = dilate ? (result | v) : (result & v);
    }
  }
  destination[out_index] = result & valid_bits(word);
}
