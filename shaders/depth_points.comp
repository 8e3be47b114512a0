#version 450
// Range pixels to world points (paper 000, section IV): each pixel's measurement, corrected by
// the sensor's offset mask, is checked (finite, positive, inside the calibrated near/far
// interval), multiplied by its ray from the per-pixel table (unit rays for radial-distance ToF
// sensors, (x, y, 1) rays for Z-depth cameras, undistortion included), and moved into the world
// with T_world_cam; optionally flying pixels at depth edges, points on steep surfaces and points
// on the robot's own body are dropped. Invalid pixels (and
// pixels without a ray: w = 0 in the table) give w = 0. Same meaning as reference/depth_points.cpp.
#extension GL_GOOGLE_include_directive : require
#ifdef STEPMAP_NATIVE_FLOAT_MAX
#extension GL_EXT_shader_atomic_float2 : require
#endif
#include "layouts/depth_points.h"

layout(local_size_x_id = STEPMAP_DEPTH_POINTS_CONST_WORKGROUP, local_size_y = 1, local_size_z = 1) in;

// Which stages this pipeline variant holds (kernels/depth_points.h, depth_points_variant). A
// stage that is off is compiled out: llvmpipe runs both sides of every branch under a lane mask,
// so a filter that the push constants switch off would still pay for its texel fetches.
layout(constant_id = STEPMAP_DEPTH_POINTS_CONST_OFFSETS) const bool kOffsets = true;
layout(constant_id = STEPMAP_DEPTH_POINTS_CONST_FLYING) const bool kFlying = true;
layout(constant_id = STEPMAP_DEPTH_POINTS_CONST_STEEP) const bool kSteep = true;
layout(constant_id = STEPMAP_DEPTH_POINTS_CONST_BODY) const bool kBody = true;
// Pixels per invocation, consecutive along a row (the image width is a multiple of it): each
// pixel's left and right neighbours are the previous and next pixel's centres, so a row of 8
// fetches 10 + 16 pixels for its neighbourhoods rather than 40.
layout(constant_id = STEPMAP_DEPTH_POINTS_CONST_ROW) const int kRow = 1;
// The fused scatter-max: each point also goes into the frame's height grid here, its row's runs
// of one cell combined (scatter_cell.glsl), so the grid needs no second pass over the points.
layout(constant_id = STEPMAP_DEPTH_POINTS_CONST_SCATTER) const bool kScatter = false;

// Inputs are read as uniform texel buffers: a texel fetch is a SIMD gather on llvmpipe, where a
// storage-buffer load is a scalar loop over the lanes (as the warp kernel found).
layout(set = 0, binding = STEPMAP_DEPTH_POINTS_BINDING_DEPTH) uniform samplerBuffer depth;    // R32_SFLOAT
layout(set = 0, binding = STEPMAP_DEPTH_POINTS_BINDING_RAYS) uniform samplerBuffer rays;     // R32G32B32A32_SFLOAT
layout(set = 0, binding = STEPMAP_DEPTH_POINTS_BINDING_OFFSETS) uniform samplerBuffer offsets;  // R32_SFLOAT
layout(std430, set = 0, binding = STEPMAP_DEPTH_POINTS_BINDING_POINTS) writeonly buffer Points { vec4 points[]; };
layout(std430, set = 0, binding = STEPMAP_DEPTH_POINTS_BINDING_BOXES) readonly buffer Boxes { BodyBoxGpu boxes[]; };
// The frame grid of the fused scatter (the scatter kernel's layers; any buffer when unused).
#ifdef STEPMAP_NATIVE_FLOAT_MAX
layout(std430, set = 0, binding = STEPMAP_DEPTH_POINTS_BINDING_HEIGHTS) buffer Heights { float heights[]; };
#else
layout(std430, set = 0, binding = STEPMAP_DEPTH_POINTS_BINDING_HEIGHTS) buffer Heights { uint heights[]; };
#endif
layout(std430, set = 0, binding = STEPMAP_DEPTH_POINTS_BINDING_COUNTS) buffer Counts { uint counts[]; };

layout(push_constant) uniform Push { DepthPointsPush p; };

#include "scatter_cell.glsl"

// One pixel's measurement and ray, fetched once and shared with its neighbours.
struct Sample {
  float d;   // range or Z, less the offset mask
  vec4 ray;  // w = 0: no ray
};

Sample fetch(int i) {
  Sample s;
  s.d = texelFetch(depth, i).r;
  if (kOffsets && p.size.y != 0u) s.d -= texelFetch(offsets, i).r;
  s.ray = texelFetch(rays, i);
  return s;
}

bool usable(float d, vec4 ray) {
  return d > 0.0 && d >= p.limits.x && d <= p.limits.y && !isinf(d) && ray.w != 0.0;
}

// A flying pixel: a ToF pixel straddling a depth edge reports a range between the two surfaces,
// so it jumps by more than `jump * d` from both of its neighbours on one axis (left and right, or
// above and below) and lies between them. A good pixel on an edge is continuous with one side.
// Neighbours outside the image or invalid do not make a pixel flying.
bool jumps_between(float d, float a, float b) {
  const float jump = p.limits.z * d;
  return abs(d - a) > jump && abs(d - b) > jump && (d - a) * (d - b) < 0.0;
}

// The tangent along one image axis: toward the neighbour (a before, b after) the pixel is
// continuous with, i.e. the smaller range step, so a pixel on a box's top edge takes the top's
// slope. Zero when neither neighbour is usable (or in the image).
vec3 tangent(vec3 c, float d, Sample a, Sample b, bool has_a, bool has_b) {
  has_a = has_a && usable(a.d, a.ray);
  has_b = has_b && usable(b.d, b.ray);
  if (has_a && (!has_b || abs(a.d - d) <= abs(b.d - d))) return a.d * a.ray.xyz - c;
  if (has_b) return b.d * b.ray.xyz - c;
  return vec3(0.0);
}

// A point on a steep surface (a wall, a box's side, a stair's riser) says only that something in
// its cell rises at least that high: a max-height map that took it would under-report every cell
// whose top the sensor never saw. So such points are dropped: the surface normal from the two
// image-axis tangents, in the world, against cos(max slope) (p.limits.w; 0 = off). Where a
// tangent is missing the slope is unknown and the point is kept.
bool steep(vec3 tx, vec3 ty) {
  const vec3 n = cross(tx, ty);
  const float n2 = dot(n, n);
  if (n2 == 0.0) return false;
  const float nz = dot(p.world_row2.xyz, n);
  return nz * nz < p.limits.w * p.limits.w * n2;
}

// The body filter: a point inside one of the robot's own boxes (legs, feet, torso, from its
// encoders and the head's mocap pose, grown by a margin for their errors) is the robot, not the
// world.
bool on_body(vec3 q) {
  for (uint b = 0u; b < p.size.w; ++b) {
    const vec3 local = vec3(dot(boxes[b].box_row0.xyz, q) + boxes[b].box_row0.w,
                            dot(boxes[b].box_row1.xyz, q) + boxes[b].box_row1.w,
                            dot(boxes[b].box_row2.xyz, q) + boxes[b].box_row2.w);
    if (all(lessThan(abs(local), boxes[b].half_size.xyz))) return true;
  }
  return false;
}

void main() {
  const int first = int(gl_GlobalInvocationID.x) * kRow;
  if (first >= int(p.size.x)) return;
  const int w = int(p.size.z);
  const int h = int(p.size.x) / w;
  const int y = first / w;
  const int x0 = first - y * w;
  const bool neighbours = (kFlying && p.limits.z > 0.0) || (kSteep && p.limits.w > 0.0);
  // The window along the row: the pixel before, the pixel, the pixel after.
  Sample before = Sample(0.0, vec4(0.0));
  Sample here = fetch(first);
  Sample after = Sample(0.0, vec4(0.0));
  if (neighbours && x0 > 0) before = fetch(first - 1);
  Run run = kNoRun;  // the fused scatter's
  for (int k = 0; k < kRow; ++k) {
    const int i = first + k;
    const int x = x0 + k;
    if (neighbours && x + 1 < w) after = fetch(i + 1);
    const float d = here.d;
    // NaN fails every comparison, so one test rejects NaN, zero, negative and out-of-interval.
    bool valid = usable(d, here.ray);
    const vec3 c = d * here.ray.xyz;
    if (neighbours && valid) {
      Sample above = Sample(0.0, vec4(0.0)), below = Sample(0.0, vec4(0.0));
      if (y > 0) above = fetch(i - w);
      if (y + 1 < h) below = fetch(i + w);
      if (kFlying && p.limits.z > 0.0) {
        valid = !((x > 0 && x + 1 < w && jumps_between(d, before.d, after.d)) ||
                  (y > 0 && y + 1 < h && jumps_between(d, above.d, below.d)));
      }
      if (kSteep && valid && p.limits.w > 0.0) {
        valid = !steep(tangent(c, d, before, after, x > 0, x + 1 < w),
                       tangent(c, d, above, below, y > 0, y + 1 < h));
      }
    }
    const vec3 world = vec3(dot(p.world_row0.xyz, c) + p.world_row0.w,
                            dot(p.world_row1.xyz, c) + p.world_row1.w,
                            dot(p.world_row2.xyz, c) + p.world_row2.w);
    if (kBody && valid && p.size.w > 0u) valid = !on_body(world);
    points[i] = valid ? vec4(world, 1.0) : vec4(0.0);
    if (kScatter && p.grid_size.z != 0u) {
      add_point(run, valid ? grid_cell(world, p.grid, p.grid_size.xy) : -1, world.z);
    }
    if (k + 1 < kRow) {
      before = here;
      here = neighbours ? after : fetch(i + 1);
    }
  }
  if (kScatter && p.grid_size.z != 0u) end_run(run);
}
