#include "stepmap/core/mocap_body.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {

std::string at_line(const YAML::Node& node) {
  return "line " + std::to_string(node.Mark().line + 1);
}

Pose parse_pose(const YAML::Node& node, const std::string& where) {
  if (!node.IsMap() || !node["translation"] || !node["rotation"]) {
    throw std::runtime_error(where +
                             ": a pose needs translation [x, y, z] and rotation [qx, qy, qz, qw]");
  }
  const auto t = node["translation"].as<std::vector<double>>();
  const auto q = node["rotation"].as<std::vector<double>>();
  if (t.size() != 3 || q.size() != 4) {
    throw std::runtime_error(where +
                             ": translation needs 3 numbers and rotation 4 (qx, qy, qz, qw)");
  }
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::abs(norm - 1.0) < 1e-3)) {
    throw std::runtime_error(
        where + ": rotation quaternion is not unit length (|q| = " + std::to_string(norm) + ")");
  }
  return make_pose({t[0], t[1], t[2]}, Eigen::Quaterniond(q[3], q[0], q[1], q[2]));
}

}  // namespace

Status validate(const MocapBody& body) {
  if (body.name.empty()) return make_error("mocap body: empty name");
  if (body.marker_labels.size() != body.markers_in_body.size()) {
    return make_error("mocap body '" + body.name +
                      "': labels and marker positions differ in count");
  }
  if (body.marker_labels.size() < 3) {
    return make_error("mocap body '" + body.name + "': needs at least three markers");
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < body.marker_labels.size(); ++i) {
    if (!seen.insert(body.marker_labels[i]).second) {
      return make_error("mocap body '" + body.name + "': marker '" + body.marker_labels[i] +
                        "' appears twice");
    }
    if (!body.markers_in_body[i].allFinite()) {
      return make_error("mocap body '" + body.name + "': marker '" + body.marker_labels[i] +
                        "' has a non-finite position");
    }
  }
  if (body.T_body_sensor) STEPMAP_TRY(validate_pose(*body.T_body_sensor, "T_body_sensor"));
  return ok_status();
}

std::string pose_to_yaml_flow(const Pose& pose) {
  const Eigen::Quaterniond q(pose.linear());
  std::ostringstream s;
  s.precision(17);
  const Eigen::Vector3d t = pose.translation();
  s << "{translation: [" << t.x() << ", " << t.y() << ", " << t.z() << "], rotation: [" << q.x()
    << ", " << q.y() << ", " << q.z() << ", " << q.w() << "]}";
  return s.str();
}

Result<std::vector<MocapBody>> read_bodies(const std::string& path) {
  std::vector<MocapBody> bodies;
  auto text = read_text_file(path, kMaxYamlFileBytes);
  if (!text) return text.error();
  try {  // std::exception: YAML::Exception, parse_pose's errors, std::bad_alloc
    const YAML::Node root = YAML::Load(*text);
    if (!root.IsMap()) return make_error(path + ": bodies.yaml needs a 'bodies' list");
    const YAML::Node list = root["bodies"];
    if (!list || !list.IsSequence()) {
      return make_error(path + ": bodies.yaml needs a 'bodies' list");
    }
    for (const YAML::Node& b : list) {
      MocapBody body;
      const std::string where = path + ": " + at_line(b);
      if (!b["name"]) return make_error(where + ": body without 'name'");
      body.name = b["name"].as<std::string>();
      if (!b["markers"] || !b["markers"].IsSequence()) {
        return make_error(where + ": body '" + body.name + "' has no 'markers' list");
      }
      for (const YAML::Node& m : b["markers"]) {
        if (!m["label"] || !m["position"]) {
          return make_error(path + ": " + at_line(m) + ": a marker needs 'label' and 'position'");
        }
        const auto p = m["position"].as<std::vector<double>>();
        if (p.size() != 3) {
          return make_error(path + ": " + at_line(m) + ": marker position needs 3 numbers");
        }
        body.marker_labels.push_back(m["label"].as<std::string>());
        body.markers_in_body.emplace_back(p[0], p[1], p[2]);
      }
      if (b["sensor"]) body.sensor = b["sensor"].as<std::string>();
      if (b["T_body_sensor"]) {
        body.T_body_sensor =
            parse_pose(b["T_body_sensor"], path + ": " + at_line(b["T_body_sensor"]));
      }
      if (auto ok = validate(body); !ok) return make_error(where + ": " + ok.message());
      bodies.push_back(std::move(body));
    }
  } catch (const std::exception& e) {
    return make_error(path + ": " + e.what());
  }
  return bodies;
}

static Status write_bodies_direct(const std::string& path, const std::vector<MocapBody>& bodies) {
  std::ostringstream s;
  s.precision(17);
  s << "bodies:\n";
  for (const MocapBody& body : bodies) {
    STEPMAP_TRY(validate(body));
    s << "  - name: " << body.name << "\n    markers:\n";
    for (std::size_t i = 0; i < body.marker_labels.size(); ++i) {
      const Eigen::Vector3d& p = body.markers_in_body[i];
      s << "      - {label: " << body.marker_labels[i] << ", position: [" << p.x() << ", " << p.y()
        << ", " << p.z() << "]}\n";
    }
    if (!body.sensor.empty()) s << "    sensor: " << body.sensor << "\n";
    if (body.T_body_sensor)
      s << "    T_body_sensor: " << pose_to_yaml_flow(*body.T_body_sensor) << "\n";
  }
  std::ofstream out(path);
  if (!out) return make_error(path + ": cannot write");
  out << s.str();
  if (!out) return make_error(path + ": write failed");
  return ok_status();
}

Status write_bodies(const std::string& path, const std::vector<MocapBody>& bodies) {
  return write_atomically(
      path, [&](const std::string& temporary) { return write_bodies_direct(temporary, bodies); });
}

}  // namespace stepmap
