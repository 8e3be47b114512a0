// The scatter-max of a run of points that fell in one cell, shared by scatter_max_heights.comp
// and depth_points.comp's fused scatter. The includer declares `heights` (uint, or float under
// STEPMAP_NATIVE_FLOAT_MAX) and `counts`, one word a cell. Same meaning as
// reference/scatter_max_heights.cpp:
//  - portable: atomicMax on an order-preserving uint encoding of the float height, so the result
//    is bit-exact whatever the order the points arrive in; 0 means "no point", below every
//    encoded height.
//  - native: atomicMax on the float itself over a grid cleared to -inf. The float maximum of a
//    set is one of its members, so this is bit-exact too, provided -0 and +0 never meet (IEEE
//    leaves max(-0, +0) open): add_point folds -0 to +0.
// A run's maximum and count are exact in any grouping, so combining points before the atomics
// (on llvmpipe each is a per-lane compare-and-swap loop) changes no bit.

uint ordered(float h) {
  const uint u = floatBitsToUint(h);
  return (u & 0x80000000u) != 0u ? ~u : (u | 0x80000000u);
}

// The cell of a world point on the grid (x0, y0, 1 / resolution; width, height), or -1 off it:
// floor() of the cell coordinate, then a range check in float before any conversion, so points
// far off the grid cannot wrap into it.
int grid_cell(vec3 q, vec4 grid, uvec2 size) {
  const float fx = floor((q.x - grid.x) * grid.z);
  const float fy = floor((q.y - grid.y) * grid.z);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < float(size.x) && fy < float(size.y))) return -1;
  return int(uint(fy) * size.x + uint(fx));
}

void scatter_run(int cell, float h, uint n) {
  if (cell < 0) return;
#ifdef STEPMAP_NATIVE_FLOAT_MAX
  atomicMax(heights[cell], h);
#else
  atomicMax(heights[cell], ordered(h));
#endif
  atomicAdd(counts[cell], n);
}

// The run an invocation is gathering: consecutive points in one cell (-1: none yet).
struct Run {
  int cell;
  float height;
  uint count;
};

const Run kNoRun = Run(-1, 0.0, 0u);

// Adds a point of height z in `cell` (-1: off the grid or invalid, skipped) to the run, first
// scattering the run when the point starts a new one. -0 is folded to +0 here.
void add_point(inout Run run, int cell, float z) {
  if (cell < 0) return;
  const float h = z == 0.0 ? 0.0 : z;
  if (cell == run.cell) {
    run.height = max(run.height, h);
    ++run.count;
  } else {
    scatter_run(run.cell, run.height, run.count);
    run = Run(cell, h, 1u);
  }
}

void end_run(Run run) {
  scatter_run(run.cell, run.height, run.count);
}
