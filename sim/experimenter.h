#pragma once
// The experimenter of the closed-loop runs: a person who edits the scene while the robot walks,
// as in the papers' experiments (a box put onto the robot's path, a moving obstacle carried
// across it and set down short of the robot). Pure edits of a Scene; the robot only sees them.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "stepmap/sim/scene.h"

namespace stepmap::sim {

// The first of `planned` (the landings of the robot's current plan, in order) at least `ahead`
// metres from `here`; none when the whole plan is nearer.
std::optional<Eigen::Vector2d> first_beyond(const std::vector<Eigen::Vector2d>& planned,
                                            const Eigen::Vector2d& here, double ahead);

// Puts object `index` down at `at`, where it stays (its path is dropped).
void put_down(Scene& scene, std::size_t index, const Eigen::Vector2d& at);

// Every moving object that would come within `distance` of one of `points` at some time in
// [now, now + horizon] (tried every `dt`) is set down where it is at `now`. The objects held, in
// scene order.
std::vector<std::size_t> hold_short_of(Scene& scene, double now,
                                       const std::vector<Eigen::Vector2d>& points, double horizon,
                                       double dt, double distance);

}  // namespace stepmap::sim
