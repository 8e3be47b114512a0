#pragma once
// The planner's lattice key arithmetic, shared by its implementation files: a key's cell indices,
// the floor of a division, and a sole's corners. Not part of the planner's interface.
#include <array>
#include <cstdint>
#include <limits>

#include "stepmap/core/robot_model.h"
#include "stepmap/planner/geometry.h"

namespace stepmap::planner::lattice {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// A lattice key's cell indices (lattice_key(): 24 bits each, offset to be non-negative).
inline long key_i(std::uint64_t key) {
  return static_cast<long>(key & 0xFFFFFFull) - (1l << 23);
}
inline long key_j(std::uint64_t key) {
  return static_cast<long>((key >> 24) & 0xFFFFFFull) - (1l << 23);
}

inline long floor_div(long a, long m) {
  return a >= 0 ? a / m : -((-a + m - 1) / m);
}

inline std::array<Vec2, 4> sole_of(const FootPose& f, const RobotModel& r) {
  return foot_corners(f, r.foot_length, r.foot_width);
}

}  // namespace stepmap::planner::lattice
