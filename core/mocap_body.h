#pragma once
// Mocap rigid bodies (DESIGN.md, Conventions/Recordings, bodies.yaml): each body's marker labels
// and their positions in the body frame, and T_body_sensor when the body carries a sensor. Bodies
// also mark objects (an obstacle, the goal) that carry no sensor.
//
//   bodies:
//     - name: head
//       markers:
//         - {label: head_1, position: [0.21, 0.03, 0.05]}
//       sensor: camera                      # optional
//       T_body_sensor: {translation: [x, y, z], rotation: [qx, qy, qz, qw]}   # optional
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/pose.h"

namespace stepmap {

struct MocapBody {
  std::string name;
  std::vector<std::string> marker_labels;
  std::vector<Eigen::Vector3d> markers_in_body;  // one per label [m]
  std::string sensor;                            // empty when the body carries none
  std::optional<Pose> T_body_sensor;
};

Status validate(const MocapBody& body);

Result<std::vector<MocapBody>> read_bodies(const std::string& path);
Status write_bodies(const std::string& path, const std::vector<MocapBody>& bodies);

// Pose as {translation: [x, y, z], rotation: [qx, qy, qz, qw]} (the Conventions' quaternion order).
std::string pose_to_yaml_flow(const Pose& pose);

}  // namespace stepmap
