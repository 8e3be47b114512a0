#pragma once
// A scene at one instant as Embree geometry, traced in packets of 16 rays (rtcIntersect16: about
// 4x single rays on these machines). One triangle mesh per object (geometry id = object index +
// 1; the floor is id 0), built in world coordinates at the requested time, so a moving object is
// a rebuild (scenes here have a few thousand triangles: well under a millisecond).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "stepmap/base/result.h"
#include "stepmap/core/robot_body.h"
#include "stepmap/sim/parallel.h"
#include "stepmap/sim/scene.h"

namespace stepmap::sim {

struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f direction = Eigen::Vector3f::UnitZ();  // need not be unit: tfar is in its units
  float tfar = 1e30f;
};

inline constexpr int kFloorId = -1;
inline constexpr int kMissId = -2;
inline constexpr int kRobotId = -3;        // the robot's own body
inline constexpr int kRobotMarkerId = -4;  // the dark markers on its head

// A box at T_world_box (its centre), of `size` along its own axes: how the robot's links are drawn.
using OrientedBox = BodyBox;  // core/robot_body.h

struct Hit {
  float t = 0;                                       // along the ray's direction (its units)
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // unit, facing the ray
  int object = kMissId;                              // scene object index, kFloorId or kMissId
};

class TracedScene {
 public:
  // The scene's geometry at time t, with moving objects at their poses then, and optionally the
  // robot's body (hits on it report kRobotId).
  static Result<TracedScene> build(const Scene& scene, double t,
                                   std::span<const OrientedBox> robot_body = {});

  TracedScene(TracedScene&&) noexcept;
  TracedScene& operator=(TracedScene&&) noexcept;
  ~TracedScene();

  // Traces any number of rays (packets of 16, the tail masked). Thread-safe: callers split
  // the rays over threads. Sets FTZ/DAZ on the calling thread, as Embree asks.
  void trace(std::span<const Ray> rays, std::span<Hit> hits) const;
  // Rays of an image band in raster order, `width` per row: traced as 4x4 tiles (coherent
  // packets, as DESIGN.md advises; 16 rays along one row are markedly slower), hits in raster
  // order.
  void trace_image(std::span<const Ray> rays, std::span<Hit> hits, std::size_t width) const;
  // The same, one ray at a time (rtcIntersect1): the baseline the packets are measured against.
  // Results agree with trace() except in the last bits of t on a few rays.
  void trace_single(std::span<const Ray> rays, std::span<Hit> hits) const;

  const Scene& scene() const { return scene_; }
  double time() const { return time_; }
  std::size_t triangle_count() const { return triangles_; }

  // Surface colour and ToF reflectivity at a hit point (floor checker, object colour).
  Colour colour_at(const Hit& hit, const Eigen::Vector3f& point) const;
  double reflectivity_at(const Hit& hit) const;

 private:
  struct Impl;
  explicit TracedScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  Scene scene_;  // a copy (scenes are small), so a TracedScene never outlives its scene
  double time_ = 0;
  std::size_t triangles_ = 0;
};

}  // namespace stepmap::sim
