#include "stepmap/sim/experimenter.h"

namespace stepmap::sim {

std::optional<Eigen::Vector2d> first_beyond(const std::vector<Eigen::Vector2d>& planned,
                                            const Eigen::Vector2d& here, double ahead) {
  for (const Eigen::Vector2d& p : planned) {
    if ((p - here).norm() >= ahead) return p;
  }
  return std::nullopt;
}

void put_down(Scene& scene, std::size_t index, const Eigen::Vector2d& at) {
  SceneObject& object = scene.objects.at(index);
  object.x = at.x();
  object.y = at.y();
  object.path.clear();
}

std::vector<std::size_t> hold_short_of(Scene& scene, double now,
                                       const std::vector<Eigen::Vector2d>& points, double horizon,
                                       double dt, double distance) {
  std::vector<std::size_t> held;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    SceneObject& object = scene.objects[i];
    if (object.path.empty()) continue;
    bool close = false;
    for (double ahead = 0; ahead <= horizon + 1e-9 && !close; ahead += dt) {
      for (const Eigen::Vector2d& p : points)
        close = close || footprint_distance(object, now + ahead, p) < distance;
    }
    if (!close) continue;
    const Pose T = object_transform(object, now);
    object.x = T.translation().x();
    object.y = T.translation().y();
    object.yaw = yaw_of(T);
    object.path.clear();
    held.push_back(i);
  }
  return held;
}

}  // namespace stepmap::sim
