#include "stepmap/core/recording.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) {
    while (!field.empty() && (field.back() == '\r' || field.back() == ' ')) field.pop_back();
    std::size_t start = 0;
    while (start < field.size() && field[start] == ' ') ++start;
    out.push_back(field.substr(start));
  }
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

bool to_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* b = s.data() + (s[0] == '+' ? 1 : 0);
  const auto [p, ec] = std::from_chars(b, s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(out);
}

// Lines of a text file with their 1-based numbers, skipping blank lines and '#' comments. The file
// must be a regular text file of at most kMaxDataFileBytes; the lines take about 2 times its size.
Result<std::vector<std::pair<std::size_t, std::string>>> content_lines(const std::string& path) {
  auto text = read_text_file(path, kMaxDataFileBytes);
  if (!text) return text.error();
  std::vector<std::pair<std::size_t, std::string>> lines;
  std::size_t number = 0, start = 0;
  while (start < text->size()) {
    std::size_t end = text->find('\n', start);
    if (end == std::string::npos) end = text->size();
    ++number;
    std::string_view line(text->data() + start, end - start);
    start = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] == '#') continue;
    lines.emplace_back(number, std::string(line));
  }
  return lines;
}

std::string where(const std::string& path, std::size_t line) {
  return path + ":" + std::to_string(line);
}

}  // namespace

Result<std::vector<SensorEntry>> read_sensors(const std::string& path) {
  std::vector<SensorEntry> sensors;
  auto text = read_text_file(path, kMaxYamlFileBytes);
  if (!text) return text.error();
  try {
    const YAML::Node root = YAML::Load(*text);
    if (!root["sensors"] || !root["sensors"].IsSequence()) {
      return make_error(path + ": sensors.yaml needs a 'sensors' list");
    }
    for (const YAML::Node& s : root["sensors"]) {
      const std::string at = path + ": line " + std::to_string(s.Mark().line + 1);
      for (const auto& item : s) {
        const auto key = item.first.as<std::string>();
        if (key != "name" && key != "kind" && key != "calibration" && key != "body") {
          return make_error(at + ": unknown field '" + key + "' (name, kind, calibration, body)");
        }
      }
      if (!s["name"] || !s["kind"]) return make_error(at + ": a sensor needs 'name' and 'kind'");
      SensorEntry e;
      e.name = s["name"].as<std::string>();
      e.kind = s["kind"].as<std::string>();
      if (e.kind != "camera" && e.kind != "tof" && e.kind != "depth") {
        return make_error(at + ": sensor '" + e.name + "': kind '" + e.kind +
                          "' is not camera, tof or depth");
      }
      if (s["calibration"]) e.calibration = s["calibration"].as<std::string>();
      if (s["body"]) e.body = s["body"].as<std::string>();
      sensors.push_back(std::move(e));
    }
  } catch (const std::exception& e) {  // YAML::Exception, std::bad_alloc: nothing escapes
    return make_error(path + ": " + e.what());
  }
  return sensors;
}

static Status write_sensors_direct(const std::string& path,
                                   const std::vector<SensorEntry>& sensors) {
  std::ofstream out(path);
  if (!out) return make_error(path + ": cannot write");
  out << "sensors:\n";
  for (const SensorEntry& s : sensors) {
    out << "  - {name: " << s.name << ", kind: " << s.kind;
    if (!s.calibration.empty()) out << ", calibration: " << s.calibration;
    if (!s.body.empty()) out << ", body: " << s.body;
    out << "}\n";
  }
  return out ? ok_status() : Status(make_error(path + ": write failed"));
}

Status write_sensors(const std::string& path, const std::vector<SensorEntry>& sensors) {
  return write_atomically(
      path, [&](const std::string& temporary) { return write_sensors_direct(temporary, sensors); });
}

namespace {

Result<std::vector<FrameEntry>> read_frames_csv_unguarded(const std::string& path) {
  auto lines = content_lines(path);
  if (!lines) return lines.error();
  if (lines->empty()) return make_error(path + ": empty (expected a header frame,t,file...)");
  const auto header = split(lines->front().second, ',');
  if (header.size() < 3 || header[0] != "frame" || header[1] != "t") {
    return make_error(where(path, lines->front().first) +
                      ": header must be frame,t,<file column>...");
  }
  std::vector<FrameEntry> frames;
  for (std::size_t i = 1; i < lines->size(); ++i) {
    const auto& [number, text] = (*lines)[i];
    const auto fields = split(text, ',');
    double index = 0, t = 0;
    if (fields.size() != header.size()) {
      return make_error(where(path, number) + ": " + std::to_string(fields.size()) +
                        " fields, the header has " + std::to_string(header.size()));
    }
    // An index is stored as uint32 (last-seen layers hold it): 1e10, -1, 1.5 or 3e33 is refused.
    const auto checked_index =
        to_double(fields[0], index) ? integer_in_range<std::uint32_t>(index) : std::nullopt;
    if (!checked_index) {
      return make_error(where(path, number) + ": field 'frame': '" + fields[0] +
                        "' is not an index (an integer in 0..4294967295)");
    }
    if (!to_double(fields[1], t)) {
      return make_error(where(path, number) + ": t '" + fields[1] + "' is not a time");
    }
    if (!frames.empty() && !(t > frames.back().t)) {
      return make_error(where(path, number) + ": time " + fields[1] + " does not increase");
    }
    FrameEntry f;
    f.index = *checked_index;
    f.t = t;
    f.files.assign(fields.begin() + 2, fields.end());
    frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace

Result<std::vector<FrameEntry>> read_frames_csv(const std::string& path) {
  return guard_reader(path, [&] { return read_frames_csv_unguarded(path); });
}

static Status write_frames_csv_direct(const std::string& path,
                                      const std::vector<FrameEntry>& frames,
                                      const std::vector<std::string>& columns) {
  std::ofstream out(path);
  if (!out) return make_error(path + ": cannot write");
  out << "frame,t";
  for (const auto& c : columns) out << ',' << c;
  out << '\n';
  char buffer[64];
  for (const FrameEntry& f : frames) {
    if (f.files.size() != columns.size()) {
      return make_error(path + ": frame " + std::to_string(f.index) + " has " +
                        std::to_string(f.files.size()) + " files for " +
                        std::to_string(columns.size()) + " columns");
    }
    const auto [p, ec] = std::to_chars(buffer, buffer + sizeof buffer, f.t);
    out << f.index << ',' << std::string(buffer, ec == std::errc() ? p : buffer);
    for (const auto& file : f.files) out << ',' << file;
    out << '\n';
  }
  return out ? ok_status() : Status(make_error(path + ": write failed"));
}

Status write_frames_csv(const std::string& path, const std::vector<FrameEntry>& frames,
                        const std::vector<std::string>& columns) {
  return write_atomically(path, [&](const std::string& temporary) {
    return write_frames_csv_direct(temporary, frames, columns);
  });
}

namespace {

Result<RobotLog> read_robot_csv_unguarded(const std::string& path) {
  auto lines = content_lines(path);
  if (!lines) return lines.error();
  if (lines->empty()) return make_error(path + ": empty (expected a header t,support,...)");
  const auto header = split(lines->front().second, ',');
  if (header.size() < 2 || header[0] != "t" || header[1] != "support") {
    return make_error(where(path, lines->front().first) + ": header must be t,support,<joint>...");
  }
  RobotLog log;
  log.joint_names.assign(header.begin() + 2, header.end());
  for (std::size_t i = 1; i < lines->size(); ++i) {
    const auto& [number, text] = (*lines)[i];
    const auto fields = split(text, ',');
    if (fields.size() != header.size()) {
      return make_error(where(path, number) + ": " + std::to_string(fields.size()) +
                        " fields, the header has " + std::to_string(header.size()));
    }
    RobotState s;
    if (!to_double(fields[0], s.t)) {
      return make_error(where(path, number) + ": t '" + fields[0] + "' is not a time");
    }
    if (fields[1] != "left" && fields[1] != "right") {
      return make_error(where(path, number) + ": support '" + fields[1] + "' is not left or right");
    }
    s.left_support = fields[1] == "left";
    for (std::size_t j = 2; j < fields.size(); ++j) {
      double angle = 0;
      if (!to_double(fields[j], angle)) {
        return make_error(where(path, number) + ": joint '" + header[j] + "' value '" + fields[j] +
                          "' is not a number");
      }
      s.joints.push_back(angle);
    }
    if (!log.states.empty() && !(s.t > log.states.back().t)) {
      return make_error(where(path, number) + ": time does not increase");
    }
    log.states.push_back(std::move(s));
  }
  return log;
}

}  // namespace

Result<RobotLog> read_robot_csv(const std::string& path) {
  return guard_reader(path, [&] { return read_robot_csv_unguarded(path); });
}

static Status write_robot_csv_direct(const std::string& path, const RobotLog& log) {
  std::ofstream out(path);
  if (!out) return make_error(path + ": cannot write");
  out.precision(17);
  out << "t,support";
  for (const auto& j : log.joint_names) out << ',' << j;
  out << '\n';
  for (const RobotState& s : log.states) {
    if (s.joints.size() != log.joint_names.size()) {
      return make_error(path + ": a state has " + std::to_string(s.joints.size()) + " joints for " +
                        std::to_string(log.joint_names.size()) + " names");
    }
    out << s.t << ',' << (s.left_support ? "left" : "right");
    for (double a : s.joints) out << ',' << a;
    out << '\n';
  }
  return out ? ok_status() : Status(make_error(path + ": write failed"));
}

Status write_robot_csv(const std::string& path, const RobotLog& log) {
  return write_atomically(
      path, [&](const std::string& temporary) { return write_robot_csv_direct(temporary, log); });
}

const SensorEntry* Recording::sensor(const std::string& name) const {
  for (const auto& s : sensors) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

const MocapBody* Recording::body(const std::string& name) const {
  for (const auto& b : bodies) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

std::filesystem::path Recording::frame_file(const std::string& sensor_name, const FrameEntry& frame,
                                            std::size_t column) const {
  return root / sensor_name / (column < frame.files.size() ? frame.files[column] : std::string());
}

namespace {

Result<Recording> open_recording_unguarded(const std::string& folder) {
  namespace fs = std::filesystem;
  Recording r;
  r.root = folder;
  std::error_code ec;
  if (!fs::is_directory(r.root, ec)) return make_error(folder + ": not a folder");
  auto sensors = read_sensors((r.root / "sensors.yaml").string());
  if (!sensors) return sensors.error();
  r.sensors = std::move(*sensors);
  auto bodies = read_bodies((r.root / "bodies.yaml").string());
  if (!bodies) return bodies.error();
  r.bodies = std::move(*bodies);
  auto mocap = read_trc((r.root / "mocap.trc").string());
  if (!mocap) return mocap.error();
  r.mocap = std::move(*mocap);
  for (const SensorEntry& s : r.sensors) {
    if (!s.body.empty() && !r.body(s.body)) {
      return make_error((r.root / "sensors.yaml").string() + ": sensor '" + s.name +
                        "' rides on body '" + s.body + "', which bodies.yaml does not define");
    }
    for (const std::string& label :
         s.body.empty() ? std::vector<std::string>{} : r.body(s.body)->marker_labels) {
      if (r.mocap.trial.marker_index(label) < 0) {
        return make_error((r.root / "mocap.trc").string() + ": marker '" + label + "' of body '" +
                          s.body + "' is not in the file");
      }
    }
    auto frames = read_frames_csv((r.root / s.name / "frames.csv").string());
    if (!frames) return frames.error();
    r.frames[s.name] = std::move(*frames);
  }
  if (fs::exists(r.root / "robot.csv", ec)) {
    auto robot = read_robot_csv((r.root / "robot.csv").string());
    if (!robot) return robot.error();
    r.robot = std::move(*robot);
    r.has_robot = true;
  }
  return r;
}

}  // namespace

Result<Recording> open_recording(const std::string& folder) {
  return guard_reader(folder, [&] { return open_recording_unguarded(folder); });
}

namespace {

Result<std::vector<StampedPoseEntry>> read_tum_trajectory_unguarded(const std::string& path) {
  auto lines = content_lines(path);
  if (!lines) return lines.error();
  std::vector<StampedPoseEntry> poses;
  for (const auto& [number, text] : *lines) {
    std::istringstream in(text);
    std::string word;
    std::vector<double> v;
    while (in >> word) {
      double x = 0;
      if (!to_double(word, x)) {
        return make_error(where(path, number) + ": '" + word + "' is not a number");
      }
      v.push_back(x);
    }
    if (v.size() != 8) {
      return make_error(where(path, number) + ": " + std::to_string(v.size()) +
                        " numbers; a TUM pose line is 'timestamp tx ty tz qx qy qz qw'");
    }
    const double norm = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (std::abs(norm - 1.0) > 1e-3) {
      return make_error(where(path, number) +
                        ": quaternion is not unit length (|q| = " + std::to_string(norm) + ")");
    }
    if (!poses.empty() && !(v[0] > poses.back().t)) {
      return make_error(where(path, number) + ": timestamp does not increase");
    }
    poses.push_back(
        {v[0], make_pose({v[1], v[2], v[3]}, Eigen::Quaterniond(v[7], v[4], v[5], v[6]))});
  }
  return poses;
}

}  // namespace

Result<std::vector<StampedPoseEntry>> read_tum_trajectory(const std::string& path) {
  return guard_reader(path, [&] { return read_tum_trajectory_unguarded(path); });
}

static Status write_tum_trajectory_direct(const std::string& path,
                                          const std::vector<StampedPoseEntry>& poses) {
  std::ofstream out(path);
  if (!out) return make_error(path + ": cannot write");
  out << "# timestamp tx ty tz qx qy qz qw\n";
  out.precision(17);
  for (const auto& p : poses) {
    const Eigen::Quaterniond q(p.pose.linear());
    const Eigen::Vector3d t = p.pose.translation();
    out << p.t << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y()
        << ' ' << q.z() << ' ' << q.w() << '\n';
  }
  return out ? ok_status() : Status(make_error(path + ": write failed"));
}

Status write_tum_trajectory(const std::string& path, const std::vector<StampedPoseEntry>& poses) {
  return write_atomically(path, [&](const std::string& temporary) {
    return write_tum_trajectory_direct(temporary, poses);
  });
}

namespace {

Result<std::vector<StampedFile>> read_tum_list_unguarded(const std::string& path) {
  auto lines = content_lines(path);
  if (!lines) return lines.error();
  std::vector<StampedFile> files;
  for (const auto& [number, text] : *lines) {
    std::istringstream in(text);
    std::string stamp, file;
    double t = 0;
    if (!(in >> stamp >> file) || !to_double(stamp, t)) {
      return make_error(where(path, number) + ": expected 'timestamp filename'");
    }
    files.push_back({t, file});
  }
  return files;
}

}  // namespace

Result<std::vector<StampedFile>> read_tum_list(const std::string& path) {
  return guard_reader(path, [&] { return read_tum_list_unguarded(path); });
}

std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<double>& a,
                                                           const std::vector<double>& b,
                                                           double max_dt) {
  struct Candidate {
    double dt;
    std::size_t i, j;
  };
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < a.size(); ++i) {
    // b is sorted by time in every TUM list: only the neighbourhood of a[i] can be within max_dt.
    const auto lo = std::lower_bound(b.begin(), b.end(), a[i] - max_dt);
    for (auto it = lo; it != b.end() && *it <= a[i] + max_dt; ++it) {
      candidates.push_back({std::abs(*it - a[i]), i, static_cast<std::size_t>(it - b.begin())});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.dt != y.dt ? x.dt < y.dt : (x.i != y.i ? x.i < y.i : x.j < y.j);
  });
  std::vector<bool> used_a(a.size()), used_b(b.size());
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (const Candidate& c : candidates) {
    if (used_a[c.i] || used_b[c.j]) continue;
    used_a[c.i] = used_b[c.j] = true;
    pairs.emplace_back(c.i, c.j);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace stepmap
