#version 450
// Ground-plane warp (paper 000, section III-B) with undistortion fused in: for each floor cell,
// its centre goes through T_cam_world, the OpenCV distortion model and K, and the raw camera image
// is sampled bilinearly there. Cells behind the camera, beyond the distortion's fold radius or
// outside the image keep their mosaic value; written cells get the frame index in last_seen.
// Same meaning as reference/warp_ground.cpp.
//
// When the mosaic has colour classes (CLASSIFY), the warp also writes each written cell's class
// into the mosaic's class layer, a byte a cell: floor or the first colour class that holds its
// colour in YUV (reference/segment_floor.cpp without the robot's footprint), and
// unseen (0) where nothing was ever written. The colour is in registers here; the segmentation
// then reads a byte a cell instead of the colour and last-seen words.
//
// Each invocation covers 4 consecutive cells of a row as vec4 lanes, with masks instead of
// branches, and writes each layer with one 16-byte store: on llvmpipe a store is a per-lane
// scatter, so one uvec4 store costs about what one uint store does (docs/PERFORMANCE.md, "warp").
// The layers therefore have a row pitch that is a multiple of 4 cells (grid_size.w below).
#extension GL_GOOGLE_include_directive : require
#include "layouts/camera_path.h"
#include "layouts/depth_points.h"
#include "layouts/warp_ground.h"

layout(local_size_x_id = STEPMAP_WARP_GROUND_CONST_GROUP_X, local_size_y_id = STEPMAP_WARP_GROUND_CONST_GROUP_Y, local_size_z = 1) in;
// Whether the distortion has a rational denominator (k4, k5, k6 not all zero): without one, the
// division is skipped. Chosen per camera by the host.
layout(constant_id = STEPMAP_WARP_GROUND_CONST_RATIONAL) const bool RATIONAL_DISTORTION = true;
// Whether the class layer is written (the mosaic has colour classes).
layout(constant_id = STEPMAP_WARP_GROUND_CONST_CLASSIFY) const bool CLASSIFY = false;
// The image's layout (kernels/warp_ground.h, WarpImageLayout): false, RGB8 as the camera gives it;
// true, RGBX8, a word a pixel.
layout(constant_id = STEPMAP_WARP_GROUND_CONST_RGBX) const bool RGBX_IMAGE = false;

// The image read as 32-bit texels of a uniform texel buffer: RGB8, 3 bytes per pixel (plus two
// padding words so the three-word read at the last pixel stays in bounds), or RGBX8, a word per
// pixel. A texel fetch is a SIMD gather on llvmpipe, where a storage-buffer load is a scalar loop
// over the lanes.
layout(set = 0, binding = STEPMAP_WARP_GROUND_BINDING_IMAGE) uniform usamplerBuffer image_words;
layout(std430, set = 0, binding = STEPMAP_WARP_GROUND_BINDING_MOSAIC) buffer Mosaic { uvec4 mosaic_rgba[]; };
layout(std430, set = 0, binding = STEPMAP_WARP_GROUND_BINDING_LAST_SEEN) buffer LastSeen { uvec4 last_seen[]; };
// The robot's own boxes this frame: a cell whose line of sight from the camera passes through one
// shows the robot, not the floor, and keeps what the mosaic held.
layout(std430, set = 0, binding = STEPMAP_WARP_GROUND_BINDING_OCCLUDERS) readonly buffer Occluders {
  vec4 occ_camera;  // camera centre in the world [m], box count
  vec4 occ_grid;    // grid x0, y0, resolution [m], unused
  BodyBoxGpu occ_boxes[];
};

// The class tables (shaders/layouts/camera_path.h) and the class layer: a byte a cell, 4 cells a
// word, 32 cells (8 words) for each 32 cells of a row, so that each 32 cells of a row are two
// 16-byte texels for the segmentation.
layout(set = 0, binding = STEPMAP_WARP_GROUND_BINDING_CLASS_Y_TABLE) uniform usamplerBuffer class_y_table;
layout(std430, set = 0, binding = STEPMAP_WARP_GROUND_BINDING_CLASS_LAYER) buffer ClassLayer { uint class_words[]; };
layout(set = 0, binding = STEPMAP_WARP_GROUND_BINDING_CLASS_UV_TABLE) uniform usamplerBuffer class_uv_table;

layout(push_constant) uniform Push { WarpGroundPush p; };

// YUV as BT.601 in OpenCV's 8-bit fixed point, exactly core/colour_classes.h's rgb_to_yuv, of
// four colours at once: vector arithmetic, no branch (a branch a cell is what costs on llvmpipe).
ivec4 clamp_byte(ivec4 v) { return clamp(v, ivec4(0), ivec4(255)); }

// The class values of four colours: two table lookups each (Y, then U and V together), the AND
// of which holds the classes that contain the colour, the first being its lowest bit; floor when
// none does.
uvec4 class_values(uvec4 rgba) {
  const ivec4 r = ivec4(rgba & 0xFFu), g = ivec4((rgba >> 8u) & 0xFFu);
  const ivec4 b = ivec4((rgba >> 16u) & 0xFFu);
  const ivec4 y = (4899 * r + 9617 * g + 1868 * b + (1 << 13)) >> 14;
  const ivec4 u = clamp_byte(((b - y) * 8061 + (128 << 14) + (1 << 13)) >> 14);
  const ivec4 v = clamp_byte(((r - y) * 14369 + (128 << 14) + (1 << 13)) >> 14);
  const ivec4 yc = clamp_byte(y);
  const ivec4 uv = 256 * u + v;
  const uvec4 ty = uvec4(texelFetch(class_y_table, yc.x).r, texelFetch(class_y_table, yc.y).r,
                         texelFetch(class_y_table, yc.z).r, texelFetch(class_y_table, yc.w).r);
  const uvec4 tuv = uvec4(texelFetch(class_uv_table, uv.x).r, texelFetch(class_uv_table, uv.y).r,
                          texelFetch(class_uv_table, uv.z).r, texelFetch(class_uv_table, uv.w).r);
  const uvec4 held = ty & tuv & 0xFFu;
  return mix(uvec4(STEPMAP_SEGMENT_CLASS0) + uvec4(findLSB(held)), uvec4(STEPMAP_SEGMENT_FLOOR),
             equal(held, uvec4(0u)));
}

uint fetch_word(uint index) { return texelFetch(image_words, int(index)).r; }

// Bits [shift, shift + 32) of the 64-bit value hi:lo, for shift in [0, 32).
uint funnel(uint lo, uint hi, uint shift) {
  // A shift by 32 is undefined in GLSL, so shift 0 is selected, not computed.
  return shift == 0u ? lo : (lo >> shift) | (hi << (32u - shift));
}

vec3 unpack_rgb(uint bits) {
  return vec3(float(bits & 0xFFu), float((bits >> 8u) & 0xFFu), float((bits >> 16u) & 0xFFu));
}

// Pixels x0 and x0 + 1 of one row from the 6 bytes starting at byte `offset`: three word fetches
// instead of four. When x0 is the last column the right neighbour is x0 itself (clamped).
void pixel_pair(uint offset, bool clamp_right, out vec3 left, out vec3 right) {
  const uint word = offset >> 2u;
  const uint shift = (offset & 3u) * 8u;
  const uint a = fetch_word(word);
  const uint b = fetch_word(word + 1u);
  const uint c = fetch_word(word + 2u);
  const uint left_bits = funnel(a, b, shift);
  const uint right_shift = shift + 24u;  // 24, 32, 40 or 48 bits into a:b:c
  const uint right_bits = right_shift < 32u ? funnel(a, b, right_shift) : funnel(b, c, right_shift - 32u);
  left = unpack_rgb(left_bits);
  right = clamp_right ? left : unpack_rgb(right_bits);
}

// Bilinear sample at (u, v), rounded and packed; meaningful for (u, v) inside [0, W-1] x [0, H-1].
// The pixel indices are clamped whatever (u, v) is, so every read stays inside the image.
uint sample_packed(float u, float v, uint img_w, uint img_h) {
  const uint x0 = min(uint(u), img_w - 1u);
  const uint y0 = min(uint(v), img_h - 1u);
  const uint y1 = min(y0 + 1u, img_h - 1u);
  const bool clamp_right = x0 + 1u >= img_w;
  const float fx = u - float(x0);
  const float fy = v - float(y0);
  vec3 p00, p10, p01, p11;
  if (RGBX_IMAGE) {
    // Two aligned words a row; the right neighbour is clamped by its index.
    const uint right = clamp_right ? 0u : 1u;
    const uint top = y0 * img_w + x0, bottom = y1 * img_w + x0;
    p00 = unpack_rgb(fetch_word(top));
    p10 = unpack_rgb(fetch_word(top + right));
    p01 = unpack_rgb(fetch_word(bottom));
    p11 = unpack_rgb(fetch_word(bottom + right));
  } else {
    pixel_pair(3u * (y0 * img_w + x0), clamp_right, p00, p10);
    pixel_pair(3u * (y1 * img_w + x0), clamp_right, p01, p11);
  }
  const vec3 top = mix(p00, p10, fx);
  const vec3 bottom = mix(p01, p11, fx);
  const uvec3 rgb = uvec3(clamp(mix(top, bottom, fy) + 0.5, 0.0, 255.0));
  return rgb.r | (rgb.g << 8u) | (rgb.b << 16u) | (255u << 24u);
}

// Whether the segment from the camera centre to the floor point (x, y, 0) meets a box (slab test
// in each box's frame), leaving out boxes that hold the camera.
bool occluded(vec2 xy) {
  const vec3 C = occ_camera.xyz, P = vec3(xy, 0.0);
  const uint n = uint(occ_camera.w);
  for (uint k = 0u; k < n; ++k) {
    const BodyBoxGpu b = occ_boxes[k];
    const vec3 c = vec3(dot(b.box_row0.xyz, C) + b.box_row0.w, dot(b.box_row1.xyz, C) + b.box_row1.w,
                        dot(b.box_row2.xyz, C) + b.box_row2.w);
    const vec3 q = vec3(dot(b.box_row0.xyz, P) + b.box_row0.w, dot(b.box_row1.xyz, P) + b.box_row1.w,
                        dot(b.box_row2.xyz, P) + b.box_row2.w);
    // A box holding the camera (the head it is mounted on) is one the camera looks out of.
    if (all(lessThan(abs(c), b.half_size.xyz))) continue;
    const vec3 d = q - c;
    float t0 = 0.0, t1 = 1.0;
    bool miss = false;
    for (int a = 0; a < 3; ++a) {
      const float h = b.half_size[a];
      if (abs(d[a]) < 1e-12) {
        miss = miss || abs(c[a]) >= h;
      } else {
        const float ta = (-h - c[a]) / d[a], tb = (h - c[a]) / d[a];
        t0 = max(t0, min(ta, tb));
        t1 = min(t1, max(ta, tb));
      }
    }
    if (!miss && t0 < t1) return true;
  }
  return false;
}

void main() {
  const uint grid_w = p.grid_size.x;
  const uint grid_h = p.grid_size.y;
  const uint pitch = p.grid_size.w;
  const uint img_w = p.frame.y;
  const uint img_h = p.frame.z;
  const uint j = gl_GlobalInvocationID.y;
  const uint i0 = gl_GlobalInvocationID.x * 4u;
  if (j >= grid_h || i0 >= grid_w) return;

  // Camera coordinates of the 4 cell centres: row . (i, j, 1) for i = i0 .. i0+3.
  const vec4 ii = vec4(float(i0)) + vec4(0.0, 1.0, 2.0, 3.0);
  const float fj = float(j);
  const vec4 cx = p.cell_to_cam_row0.x * ii + (p.cell_to_cam_row0.y * fj + p.cell_to_cam_row0.z);
  const vec4 cy = p.cell_to_cam_row1.x * ii + (p.cell_to_cam_row1.y * fj + p.cell_to_cam_row1.z);
  const vec4 cz = p.cell_to_cam_row2.x * ii + (p.cell_to_cam_row2.y * fj + p.cell_to_cam_row2.z);

  const bvec4 in_front = greaterThan(cz, vec4(0.0));
  const vec4 inv_z = 1.0 / cz;
  const vec4 x = cx * inv_z;
  const vec4 y = cy * inv_z;
  const vec4 r2 = x * x + y * y;
  const bvec4 before_fold = lessThan(r2, vec4(p.cell_to_cam_row0.w));
  const vec4 r4 = r2 * r2;
  const vec4 r6 = r4 * r2;
  vec4 radial = 1.0 + p.distortion_a.x * r2 + p.distortion_a.y * r4 + p.distortion_b.x * r6;
  if (RATIONAL_DISTORTION) {
    radial /= 1.0 + p.distortion_b.y * r2 + p.distortion_b.z * r4 + p.distortion_b.w * r6;
  }
  const vec4 xd = x * radial + 2.0 * p.distortion_a.z * x * y + p.distortion_a.w * (r2 + 2.0 * x * x);
  const vec4 yd = y * radial + p.distortion_a.z * (r2 + 2.0 * y * y) + 2.0 * p.distortion_a.w * x * y;
  const vec4 u = p.intrinsics.x * xd + p.intrinsics.z;
  const vec4 v = p.intrinsics.y * yd + p.intrinsics.w;
  const bvec4 in_image = bvec4(uvec4(greaterThanEqual(u, vec4(0.0))) & uvec4(greaterThanEqual(v, vec4(0.0))) &
                               uvec4(lessThanEqual(u, vec4(float(img_w - 1u)))) &
                               uvec4(lessThanEqual(v, vec4(float(img_h - 1u)))));
  const bvec4 in_grid = lessThan(uvec4(i0) + uvec4(0u, 1u, 2u, 3u), uvec4(grid_w));
  bvec4 write = bvec4(uvec4(in_front) & uvec4(before_fold) & uvec4(in_image) & uvec4(in_grid));
  if (!any(write)) return;
  if (occ_camera.w > 0.0) {
    const float y = occ_grid.y + (fj + 0.5) * occ_grid.z;
    for (int l = 0; l < 4; ++l) {
      if (write[l] && occluded(vec2(occ_grid.x + (ii[l] + 0.5) * occ_grid.z, y))) write[l] = false;
    }
    if (!any(write)) return;
  }

  const uint quad = (j * pitch + i0) >> 2u;
  uvec4 old_rgba = uvec4(0u);
  uvec4 stamp = uvec4(p.frame.x);
  if (!all(write)) {  // keep what the mosaic holds where this frame does not write
    old_rgba = mosaic_rgba[quad];
    stamp = last_seen[quad];
  }
  // All four lanes are sampled and the mask selects (cheaper than four divergent branches). A
  // masked-out lane may hold any (u, v), even NaN: sample_packed clamps its pixel indices, so its
  // reads stay in bounds, and its value is discarded.
  const uvec4 sampled = uvec4(sample_packed(u.x, v.x, img_w, img_h), sample_packed(u.y, v.y, img_w, img_h),
                              sample_packed(u.z, v.z, img_w, img_h), sample_packed(u.w, v.w, img_w, img_h));
  stamp = mix(stamp, uvec4(p.frame.x), write);
  mosaic_rgba[quad] = mix(old_rgba, sampled, write);
  last_seen[quad] = stamp;
  if (CLASSIFY) {
    // The four class bytes, and those of the mosaic where this frame does not write.
    const uint class_index = j * STEPMAP_CLASS_LAYER_ROW_WORDS(grid_w) + i0 / 4u;
    const uvec4 value = class_values(sampled);
    const uint written = value.x | (value.y << 8u) | (value.z << 16u) | (value.w << 24u);
    const uvec4 keep4 = mix(uvec4(0xFFu), uvec4(0u), write);
    const uint keep = keep4.x | (keep4.y << 8u) | (keep4.z << 16u) | (keep4.w << 24u);
    const uint old_classes = keep == 0u ? 0u : class_words[class_index];
    class_words[class_index] = (written & ~keep) | (old_classes & keep);
  }
}
