#include "stepmap/mapping/online_mapper.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "stepmap/core/grid_spec.h"

namespace stepmap::mapping {

namespace {

std::string name_of(SensorId s) {
  return (s.kind == SensorKind::Camera ? "camera " : "range sensor ") + std::to_string(s.index);
}

const CameraModel& camera_model(const MapSettings& settings, SensorId s) {
  return s.kind == SensorKind::Camera ? settings.cameras[s.index].camera
                                      : settings.ranges[s.index].camera;
}

}  // namespace

OnlineMapper::OnlineMapper(std::unique_ptr<MapBuilder> builder, std::size_t max_pending)
    : builder_(std::move(builder)), max_pending_(std::max<std::size_t>(max_pending, 1)) {
  cameras_.resize(builder_->settings().cameras.size());
  ranges_.resize(builder_->settings().ranges.size());
}

std::size_t OnlineMapper::add_body(const localize::PoseHistoryOptions& options) {
  bodies_.emplace_back(options);
  return bodies_.size() - 1;
}

Status OnlineMapper::push_body_pose(std::size_t body, double t_mocap, const Pose& T_world_body) {
  if (body >= bodies_.size()) return make_error("body " + std::to_string(body) + ": no such body");
  if (Status s = bodies_[body].push(t_mocap, T_world_body); !s)
    return make_error("body " + std::to_string(body) + ": " + s.message());
  return ok_status();
}

OnlineMapper::Mount* OnlineMapper::mount_of(SensorId sensor) {
  std::vector<Mount>& mounts = sensor.kind == SensorKind::Camera ? cameras_ : ranges_;
  return sensor.index < mounts.size() ? &mounts[sensor.index] : nullptr;
}

Status OnlineMapper::mount(SensorId sensor, std::size_t body, const Pose& T_body_sensor) {
  Mount* m = mount_of(sensor);
  if (!m) return make_error(name_of(sensor) + ": no such sensor in the map settings");
  if (body >= bodies_.size()) return make_error("body " + std::to_string(body) + ": no such body");
  STEPMAP_TRY(validate_pose(T_body_sensor, "T_body_sensor"));
  m->body = body;
  m->T_body_sensor = T_body_sensor;
  return ok_status();
}

Result<Pose> OnlineMapper::admit(SensorId sensor, double t, const std::optional<Pose>& given) {
  const std::string name = name_of(sensor);
  Mount* m = mount_of(sensor);
  if (!m) return make_error(name + ": no such sensor in the map settings");
  if (!std::isfinite(t)) return make_error(name + ": the timestamp is not finite");
  if (m->last_t && !(t > *m->last_t)) {
    return make_error(name + ": frame at t = " + std::to_string(t) +
                      " s is not after its last one (t = " + std::to_string(*m->last_t) +
                      " s); refused, so that no older frame overwrites newer cells");
  }
  const auto same = [&](const Waiting& w) {
    return w.sensor.kind == sensor.kind && w.sensor.index == sensor.index;
  };
  if (static_cast<std::size_t>(std::count_if(waiting_.begin(), waiting_.end(), same)) >=
      max_pending_) {
    return make_error(name + ": " + std::to_string(max_pending_) +
                      " frames already wait for update()");
  }
  if (given) {
    if (Status s = validate_pose(*given, "T_world_sensor"); !s)
      return make_error(name + ": " + s.message());
    return *given;
  }
  if (!m->body) return make_error(name + ": no pose given and the sensor is mounted on no body");
  auto T_world_body = bodies_[*m->body].at_sensor_time(t);
  if (!T_world_body) return make_error(name + ": " + T_world_body.message());
  return *T_world_body * m->T_body_sensor;
}

void OnlineMapper::enqueue(Waiting w) {
  mount_of(w.sensor)->last_t = w.t;
  waiting_.push_back(std::move(w));
}

Status OnlineMapper::add_image(std::uint32_t camera, double t, const ImageRGB8View& rgb,
                               std::optional<Pose> T_world_sensor) {
  const SensorId id{SensorKind::Camera, camera};
  auto pose = admit(id, t, T_world_sensor);
  if (!pose) return pose.error();
  const CameraModel& model = camera_model(builder_->settings(), id);
  if (rgb.width != model.width || rgb.height != model.height ||
      rgb.pixels.size() != std::size_t{model.width} * model.height * 3) {
    return make_error(name_of(id) + ": an RGB8 image of " + std::to_string(rgb.width) + "x" +
                      std::to_string(rgb.height) + " (" + std::to_string(rgb.pixels.size()) +
                      " bytes); the camera is " + std::to_string(model.width) + "x" +
                      std::to_string(model.height));
  }
  Waiting w{id, t, *pose, ImageRGB8(rgb.width, rgb.height), {}};
  std::copy(rgb.pixels.begin(), rgb.pixels.end(), w.image.pixels.begin());
  enqueue(std::move(w));
  return ok_status();
}

Status OnlineMapper::add_depth(std::uint32_t range, double t, std::span<const std::uint16_t> counts,
                               double counts_per_metre, std::optional<Pose> T_world_sensor) {
  if (!(counts_per_metre > 0) || !std::isfinite(counts_per_metre)) {
    return make_error("range sensor " + std::to_string(range) +
                      ": counts_per_metre must be a positive number");
  }
  std::vector<float> metres(counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i)
    metres[i] = static_cast<float>(counts[i] / counts_per_metre);
  return add_ranges(range, t, metres, T_world_sensor);
}

Status OnlineMapper::add_ranges(std::uint32_t range, double t, std::span<const float> metres,
                                std::optional<Pose> T_world_sensor) {
  const SensorId id{SensorKind::Range, range};
  auto pose = admit(id, t, T_world_sensor);
  if (!pose) return pose.error();
  const CameraModel& model = camera_model(builder_->settings(), id);
  if (metres.size() != std::size_t{model.width} * model.height) {
    return make_error(name_of(id) + ": " + std::to_string(metres.size()) +
                      " ranges; the sensor is " + std::to_string(model.width) + "x" +
                      std::to_string(model.height));
  }
  enqueue(Waiting{id, t, *pose, {}, std::vector<float>(metres.begin(), metres.end())});
  return ok_status();
}

namespace {

// The cells where `now` differs from `before` (all of them without a `before`), as a box.
template <typename T, typename Same>
CellBox changed_box(const GridSpec& g, const std::vector<T>& now,
                    const std::optional<std::vector<T>>& before, Same same) {
  if (!before || before->size() != now.size()) return CellBox::all(g);
  CellBox box;
  for (std::uint32_t j = 0; j < g.height; ++j)
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const std::size_t c = g.index(i, j);
      if (!same(now[c], (*before)[c])) box.add(i, j);
    }
  return box;
}

}  // namespace

void OnlineMapper::note_changes(const MapRequest& want) {
  const MapOutputs& out = builder_->outputs();
  changed_ = {};
  if (want.occupancy) {
    changed_.occupancy = changed_box(out.occupancy.grid, out.occupancy.cells, last_occupancy_,
                                     [](std::int8_t a, std::int8_t b) { return a == b; });
    last_occupancy_ = out.occupancy.cells;
  }
  if (want.heights) {
    changed_.heights =
        changed_box(out.heights.grid, out.heights.height, last_heights_,
                    [](float a, float b) { return a == b || (std::isnan(a) && std::isnan(b)); });
    last_heights_ = out.heights.height;
  }
}

Status OnlineMapper::update(const MapRequest& want, std::span<const BodyBox> body) {
  changed_ = {};
  std::vector<Waiting> frames = std::move(waiting_);
  waiting_.clear();
  std::stable_sort(frames.begin(), frames.end(),
                   [](const Waiting& a, const Waiting& b) { return a.t < b.t; });
  Status first_error = ok_status();
  std::vector<bool> taken(frames.size(), false);
  std::size_t left = frames.size();
  bool fetched = false;
  while (left > 0) {
    // One round: the earliest waiting frame of each sensor, in timestamp order.
    std::vector<std::size_t> round;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (taken[i]) continue;
      const bool seen = std::any_of(round.begin(), round.end(), [&](std::size_t r) {
        return frames[r].sensor.kind == frames[i].sensor.kind &&
               frames[r].sensor.index == frames[i].sensor.index;
      });
      if (!seen) round.push_back(i);
    }
    std::vector<CameraInput> images;
    std::vector<RangeInput> ranges;
    for (std::size_t r : round) {
      taken[r] = true;
      const Waiting& w = frames[r];
      if (w.sensor.kind == SensorKind::Camera)
        images.push_back({w.sensor.index, w.image, w.T_world_sensor});
      else
        ranges.push_back({w.sensor.index, w.metres, w.T_world_sensor});
    }
    left -= round.size();
    if (next_index_ == kNeverSeen) {
      dropped_ += left + round.size();
      return make_error("update: the frame indices (32 bits) are used up");
    }
    MapFrame frame;
    frame.index = next_index_++;
    frame.body = body;
    frame.images = images;
    frame.ranges = ranges;
    // The request goes with the last round only: the earlier ones bring nothing back.
    const bool last = left == 0;
    if (Status s = builder_->update(frame, last ? want : MapRequest{}); !s) {
      dropped_ += round.size();
      if (first_error) first_error = s;
      if (builder_->device_lost()) return s;
    } else {
      fetched = last;
    }
  }
  if (!fetched) {
    if (Status s = builder_->fetch(want); !s) {
      changed_ = {};
      return first_error ? s : first_error;
    }
  }
  note_changes(want);
  return first_error;
}

}  // namespace stepmap::mapping
