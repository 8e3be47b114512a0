#version 450
// Ground-plane warp (paper 000, section III-B) with undistortion fused in: for each floor cell,
// its centre goes through T_cam_world, the OpenCV distortion model and K, and the raw camera image
// is sampled bilinearly there. Cells behind the camera, beyond the distortion's fold radius or
// outside the image keep their mosaic value; written cells get the frame index in last_seen.
// Same meaning as reference/warp_ground.cpp.
//
// Each invocation covers 4 consecutive cells of a row as vec4 lanes, with masks instead of
// branches, and writes each layer with one 16-byte store: on llvmpipe a store is a per-lane
// scatter, so one uvec4 store costs about what one uint store does (measured: stores alone went
// from 3.0 to 1.5 ms on a 1000x1000 grid). The layers therefore have a row pitch that is a
// multiple of 4 cells (grid_size.w below).
#extension GL_GOOGLE_include_directive : require
#include "layouts/warp_ground.h"

layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;
// Whether the distortion has a rational denominator (k4, k5, k6 not all zero): without one, the
// division is skipped. Chosen per camera by the host.
layout(constant_id = 2) const bool RATIONAL_DISTORTION = true;

// The raw RGB8 image, 3 bytes per pixel, read as 32-bit texels of a uniform texel buffer (plus one
// padding word so the last pixel's two-word read stays in bounds). A texel fetch is a SIMD gather
// on llvmpipe, where a storage-buffer load is a scalar loop over the lanes.
layout(set = 0, binding = 0) uniform usamplerBuffer image_words;
layout(std430, set = 0, binding = 1) buffer Mosaic { uvec4 mosaic_rgba[]; };
layout(std430, set = 0, binding = 2) buffer LastSeen { uvec4 last_seen[]; };

layout(push_constant) uniform Push { WarpGroundPush p; };

// The 24 bits of the pixel whose first byte is at `offset`, in the low bits.
uint pixel_bits(uint offset) {
  const uint word = offset >> 2u;
  const uint shift = (offset & 3u) * 8u;
  const uint lo = texelFetch(image_words, int(word)).r >> shift;
  // Shifting by 32 is undefined: the next word is needed only when fewer than 24 bits remain.
  const uint hi = shift > 8u ? (texelFetch(image_words, int(word + 1u)).r << (32u - shift)) : 0u;
  return lo | hi;
}

vec3 unpack_rgb(uint bits) {
  return vec3(float(bits & 0xFFu), float((bits >> 8u) & 0xFFu), float((bits >> 16u) & 0xFFu));
}

// Bilinear sample at (u, v), already known to lie inside [0, W-1] x [0, H-1], rounded and packed.
uint sample_packed(float u, float v, uint img_w, uint img_h) {
  const uint x0 = min(uint(u), img_w - 1u);
  const uint y0 = min(uint(v), img_h - 1u);
  const uint x1 = min(x0 + 1u, img_w - 1u);
  const uint y1 = min(y0 + 1u, img_h - 1u);
  const float fx = u - float(x0);
  const float fy = v - float(y0);
  const vec3 top = mix(unpack_rgb(pixel_bits(3u * (y0 * img_w + x0))),
                       unpack_rgb(pixel_bits(3u * (y0 * img_w + x1))), fx);
  const vec3 bottom = mix(unpack_rgb(pixel_bits(3u * (y1 * img_w + x0))),
                          unpack_rgb(pixel_bits(3u * (y1 * img_w + x1))), fx);
  const uvec3 rgb = uvec3(clamp(mix(top, bottom, fy) + 0.5, 0.0, 255.0));
  return rgb.r | (rgb.g << 8u) | (rgb.b << 16u) | (255u << 24u);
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
  const bvec4 write = bvec4(uvec4(in_front) & uvec4(before_fold) & uvec4(in_image) & uvec4(in_grid));
  if (!any(write)) return;

  const uint quad = (j * pitch + i0) >> 2u;
  uvec4 rgba = uvec4(0u);
  uvec4 stamp = uvec4(p.frame.x);
  if (!all(write)) {  // keep what the mosaic holds where this frame does not write
    rgba = mosaic_rgba[quad];
    stamp = last_seen[quad];
  }
  if (write.x) rgba.x = sample_packed(u.x, v.x, img_w, img_h);
  if (write.y) rgba.y = sample_packed(u.y, v.y, img_w, img_h);
  if (write.z) rgba.z = sample_packed(u.z, v.z, img_w, img_h);
  if (write.w) rgba.w = sample_packed(u.w, v.w, img_w, img_h);
  stamp = mix(stamp, uvec4(p.frame.x), write);
  mosaic_rgba[quad] = rgba;
  last_seen[quad] = stamp;
}
