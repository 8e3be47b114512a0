#pragma once
// Recordings (DESIGN.md, Conventions/Recordings): one folder with sensors.yaml, bodies.yaml,
// mocap.trc, a folder of frames per sensor with frames.csv, and robot.csv; and TUM RGB-D style
// data (trajectory files, timestamped image lists, 16-bit depth at 5000 counts per metre), so the
// mapping paths also run on data nobody simulated.
//
//   sensors.yaml:
//     sensors:
//       - {name: head_camera, kind: camera, calibration: head_camera.yaml, body: head}
//       - {name: tof, kind: tof, calibration: tof.yaml, body: head}
//   <sensor>/frames.csv:   frame,t,file[,file2...]   (file names relative to the sensor folder)
//   robot.csv:             t,support,<joint>...      (support: left | right; angles in radians)
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/mocap.h"
#include "stepmap/core/mocap_body.h"
#include "stepmap/core/pose.h"

namespace stepmap {

struct SensorEntry {
  std::string name;
  std::string kind;         // camera | tof | depth
  std::string calibration;  // file, relative to the recording
  std::string body;         // the mocap body it rides on (empty: fixed in the world)
};

struct FrameEntry {
  std::uint32_t index = 0;
  double t = 0;                    // sensor clock [s]
  std::vector<std::string> files;  // relative to the sensor's folder
};

struct RobotState {
  double t = 0;
  bool left_support = true;
  std::vector<double> joints;  // radians, in the order of RobotLog::joint_names
};

struct RobotLog {
  std::vector<std::string> joint_names;
  std::vector<RobotState> states;
};

Result<std::vector<SensorEntry>> read_sensors(const std::string& path);
Status write_sensors(const std::string& path, const std::vector<SensorEntry>& sensors);

// `columns` names the file columns for the header (e.g. {"range", "amplitude"}).
Result<std::vector<FrameEntry>> read_frames_csv(const std::string& path);
Status write_frames_csv(const std::string& path, const std::vector<FrameEntry>& frames,
                        const std::vector<std::string>& columns = {"file"});

Result<RobotLog> read_robot_csv(const std::string& path);
Status write_robot_csv(const std::string& path, const RobotLog& log);

struct Recording {
  std::filesystem::path root;
  std::vector<SensorEntry> sensors;
  std::vector<MocapBody> bodies;
  MocapFile mocap;
  std::map<std::string, std::vector<FrameEntry>> frames;  // by sensor name
  RobotLog robot;                                         // empty without robot.csv
  bool has_robot = false;

  const SensorEntry* sensor(const std::string& name) const;
  const MocapBody* body(const std::string& name) const;
  std::filesystem::path frame_file(const std::string& sensor, const FrameEntry& frame,
                                   std::size_t column = 0) const;
};

// Reads the whole layout; errors name the file and what was wrong (a sensor whose body is not in
// bodies.yaml, a missing frames.csv, ...). robot.csv is optional.
Result<Recording> open_recording(const std::string& folder);

// --- TUM RGB-D ---------------------------------------------------------------------------------
struct StampedPoseEntry {
  double t = 0;
  Pose pose = Pose::Identity();  // T_world_X
};
struct StampedFile {
  double t = 0;
  std::string file;
};

// "timestamp tx ty tz qx qy qz qw" per line; '#' comments.
Result<std::vector<StampedPoseEntry>> read_tum_trajectory(const std::string& path);
Status write_tum_trajectory(const std::string& path, const std::vector<StampedPoseEntry>& poses);
// "timestamp filename" per line (rgb.txt, depth.txt).
Result<std::vector<StampedFile>> read_tum_list(const std::string& path);

// Pairs each entry of `a` with the nearest entry of `b` within max_dt (TUM's associate.py rule:
// each b used once, closest pairs first). Returns index pairs sorted by a's index.
std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<double>& a,
                                                           const std::vector<double>& b,
                                                           double max_dt);

inline constexpr double kTumDepthCountsPerMetre = 5000.0;

}  // namespace stepmap
