#version 450
// Ground-plane warp (paper 000, section III-B) with undistortion fused in: for each floor cell,
// its centre goes through T_cam_world, the OpenCV distortion model and K, and the raw camera image
// is sampled bilinearly there. Cells behind the camera, beyond the distortion's fold radius or
// outside the image keep their mosaic value; written cells get the frame index in last_seen.
// Same meaning as reference/warp_ground.cpp.
#extension GL_GOOGLE_include_directive : require
#include "layouts/warp_ground.h"

layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z = 1) in;
// Cells each invocation covers along x: amortises the per-invocation set-up and lets the
// projection advance by one column of the cell->camera map per cell.
layout(constant_id = 2) const uint CELLS_PER_INVOCATION = 1;

// The raw RGB8 image, 3 bytes per pixel, packed into 32-bit words (plus one padding word so the
// last pixel's two-word read stays in bounds).
layout(std430, set = 0, binding = 0) readonly buffer Image { uint image_words[]; };
layout(std430, set = 0, binding = 1) buffer Mosaic { uint mosaic_rgba[]; };
layout(std430, set = 0, binding = 2) buffer LastSeen { uint last_seen[]; };

layout(push_constant) uniform Push { WarpGroundPush p; };

// The 24 bits of the pixel whose first byte is at `offset`, in the low bits.
uint pixel_bits(uint offset) {
  uint word = offset >> 2u;
  uint shift = (offset & 3u) * 8u;
  uint lo = image_words[word] >> shift;
  // A shift by 32 is undefined in GLSL: the high word contributes only when shift > 8 bits short.
  uint hi = shift > 8u ? (image_words[word + 1u] << (32u - shift)) : 0u;
  return lo | hi;
}

vec3 unpack_rgb(uint bits) {
  return vec3(float(bits & 0xFFu), float((bits >> 8u) & 0xFFu), float((bits >> 16u) & 0xFFu));
}

void main() {
  const uint grid_w = p.grid_size.x;
  const uint grid_h = p.grid_size.y;
  const uint img_w = p.grid_size.z;
  const uint img_h = p.grid_size.w;
  const uint j = gl_GlobalInvocationID.y;
  const uint i0 = gl_GlobalInvocationID.x * CELLS_PER_INVOCATION;
  if (j >= grid_h || i0 >= grid_w) return;

  const float r2_fold = p.cell_to_cam_row0.w;
  const vec3 step_i = vec3(p.cell_to_cam_row0.x, p.cell_to_cam_row1.x, p.cell_to_cam_row2.x);
  vec3 cam = vec3(dot(p.cell_to_cam_row0.xyz, vec3(float(i0), float(j), 1.0)),
                  dot(p.cell_to_cam_row1.xyz, vec3(float(i0), float(j), 1.0)),
                  dot(p.cell_to_cam_row2.xyz, vec3(float(i0), float(j), 1.0)));
  const float u_max = float(img_w - 1u);
  const float v_max = float(img_h - 1u);

  for (uint k = 0u; k < CELLS_PER_INVOCATION; ++k) {
    const uint i = i0 + k;
    if (i >= grid_w) break;
    // Recomputing from the row (not accumulating) keeps every cell's error independent of k.
    const vec3 c = (k == 0u) ? cam : cam + float(k) * step_i;
    if (!(c.z > 0.0)) continue;  // behind the camera
    const float x = c.x / c.z;
    const float y = c.y / c.z;
    const float r2 = x * x + y * y;
    if (!(r2 < r2_fold)) continue;  // beyond the fold: distortion no longer monotonic
    const float r4 = r2 * r2;
    const float r6 = r4 * r2;
    const float radial = (1.0 + p.distortion_a.x * r2 + p.distortion_a.y * r4 + p.distortion_b.x * r6) /
                         (1.0 + p.distortion_b.y * r2 + p.distortion_b.z * r4 + p.distortion_b.w * r6);
    const float xd = x * radial + 2.0 * p.distortion_a.z * x * y + p.distortion_a.w * (r2 + 2.0 * x * x);
    const float yd = y * radial + p.distortion_a.z * (r2 + 2.0 * y * y) + 2.0 * p.distortion_a.w * x * y;
    const float u = p.intrinsics.x * xd + p.intrinsics.z;
    const float v = p.intrinsics.y * yd + p.intrinsics.w;
    if (!(u >= 0.0 && v >= 0.0 && u <= u_max && v <= v_max)) continue;

    const uint x0 = min(uint(u), img_w - 1u);
    const uint y0 = min(uint(v), img_h - 1u);
    const uint x1 = min(x0 + 1u, img_w - 1u);
    const uint y1 = min(y0 + 1u, img_h - 1u);
    const float fx = u - float(x0);
    const float fy = v - float(y0);
    const uint row0 = y0 * img_w;
    const uint row1 = y1 * img_w;
    const vec3 p00 = unpack_rgb(pixel_bits(3u * (row0 + x0)));
    const vec3 p10 = unpack_rgb(pixel_bits(3u * (row0 + x1)));
    const vec3 p01 = unpack_rgb(pixel_bits(3u * (row1 + x0)));
    const vec3 p11 = unpack_rgb(pixel_bits(3u * (row1 + x1)));
    const vec3 top = mix(p00, p10, fx);
    const vec3 bottom = mix(p01, p11, fx);
    const uvec3 rgb = uvec3(clamp(mix(top, bottom, fy) + 0.5, 0.0, 255.0));

    const uint cell = j * grid_w + i;
    mosaic_rgba[cell] = rgb.r | (rgb.g << 8u) | (rgb.b << 16u) | (255u << 24u);
    last_seen[cell] = p.frame.x;
  }
}
