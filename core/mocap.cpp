#include "stepmap/core/mocap.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Splits on tabs when the line has any (empty fields are meaningful: unseen markers), otherwise
// on runs of blanks.
std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  if (line.find('\t') != std::string_view::npos) {
    std::size_t start = 0;
    while (true) {
      const std::size_t tab = line.find('\t', start);
      fields.push_back(trim(line.substr(start, tab == std::string_view::npos ? tab : tab - start)));
      if (tab == std::string_view::npos) break;
      start = tab + 1;
    }
  } else {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      const std::size_t start = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      if (i > start) fields.push_back(line.substr(start, i - start));
    }
  }
  return fields;
}

// Parses a whole field as a double; nullopt-like false on anything else.
bool parse_double(std::string_view field, double& out) {
  if (field.empty()) return false;
  if (field.front() == '+') field.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), out);
  return ec == std::errc() && ptr == field.data() + field.size();
}

struct Line {
  std::string_view text;
  std::size_t number = 0;  // 1-based
};

std::vector<Line> split_lines(std::string_view text, bool& ends_with_newline) {
  std::vector<Line> lines;
  std::size_t start = 0, number = 1;
  ends_with_newline = !text.empty() && (text.back() == '\n' || text.back() == '\r');
  while (start < text.size()) {
    std::size_t end = text.find_first_of("\r\n", start);
    if (end == std::string_view::npos) end = text.size();
    lines.push_back({text.substr(start, end - start), number++});
    if (end < text.size() && text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') {
      ++end;
    }
    start = end + 1;
  }
  return lines;
}

std::string format_number(double v) {
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc() ? std::string(buffer, ptr) : std::string("nan");
}

}  // namespace

int MocapTrial::marker_index(std::string_view label) const {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == label) return static_cast<int>(i);
  }
  return -1;
}

bool marker_seen(const Eigen::Vector3d& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

Result<double> units_per_metre(std::string_view units) {
  const std::string u = lower(trim(units));
  if (u == "mm") return 1000.0;
  if (u == "cm") return 100.0;
  if (u == "m") return 1.0;
  return make_error("unknown length unit '" + std::string(units) + "' (mm, cm or m)");
}

Status validate(const MocapTrial& trial) {
  if (!(trial.rate_hz > 0) || !std::isfinite(trial.rate_hz)) {
    return make_error("mocap trial: frame rate must be positive");
  }
  if (trial.positions.size() != trial.times.size() * trial.labels.size()) {
    return make_error("mocap trial: " + std::to_string(trial.positions.size()) + " positions for " +
                      std::to_string(trial.times.size()) + " frames of " +
                      std::to_string(trial.labels.size()) + " markers");
  }
  for (std::size_t f = 0; f < trial.times.size(); ++f) {
    if (!std::isfinite(trial.times[f]) || (f > 0 && !(trial.times[f] > trial.times[f - 1]))) {
      return make_error("mocap trial: time of frame " + std::to_string(trial.first_frame + f) +
                        " is not finite or does not increase");
    }
  }
  return ok_status();
}

std::vector<MarkerGaps> marker_gaps(const MocapTrial& trial) {
  std::vector<MarkerGaps> gaps(trial.marker_count());
  for (std::size_t m = 0; m < trial.marker_count(); ++m) {
    std::size_t run = 0;
    for (std::size_t f = 0; f <= trial.frame_count(); ++f) {
      const bool missing = f < trial.frame_count() && !marker_seen(trial.at(f, m));
      if (missing) {
        ++run;
        ++gaps[m].missing_frames;
      } else if (run > 0) {
        ++gaps[m].gaps;
        gaps[m].longest_gap = std::max(gaps[m].longest_gap, run);
        run = 0;
      }
    }
  }
  return gaps;
}

// --- TRC -------------------------------------------------------------------------------------

namespace {

// The dense trial holds rows x markers samples however few fields the rows have; a file may claim
// at most this many per byte of its text (a tab-separated unseen sample takes 3 bytes, a seen one
// more), so a wide label row over many short rows cannot grow memory with the square of the file.
constexpr std::size_t kMaxSamplesPerByte = 4;

Result<MocapFile> parse_trc_unguarded(std::string_view text, const std::string& name) {
  bool ends_with_newline = false;
  const std::vector<Line> lines = split_lines(text, ends_with_newline);
  auto where = [&](const Line& line) {
    return name + ":" + std::to_string(line.number);
  };
  if (lines.empty() || trim(lines[0].text).rfind("PathFileType", 0) != 0) {
    return make_error(name + ": not a TRC file (line 1 does not start with PathFileType)");
  }
  if (lines.size() < 4) return make_error(name + ": truncated TRC header (fewer than 4 lines)");

  MocapFile file;
  auto note = [&](std::string s) {
    file.notes.push_back(std::move(s));
  };

  // Header: keys on line 2, values on line 3, matched by name, not position.
  const auto keys = split_fields(lines[1].text);
  const auto values = split_fields(lines[2].text);
  std::map<std::string, std::string> header;
  for (std::size_t i = 0; i < keys.size() && i < values.size(); ++i) {
    if (!keys[i].empty()) header[std::string(keys[i])] = std::string(values[i]);
  }
  if (keys.size() != values.size()) {
    note(where(lines[2]) + ": " + std::to_string(keys.size()) + " header names but " +
         std::to_string(values.size()) + " values");
  }
  auto header_number = [&](const char* key, double& out) {
    const auto it = header.find(key);
    return it != header.end() && parse_double(trim(it->second), out);
  };

  double rate = 0;
  if (!header_number("DataRate", rate) || !(rate > 0)) {
    if (header_number("CameraRate", rate) && rate > 0) {
      note("DataRate missing or invalid; CameraRate " + format_number(rate) + " Hz used");
    } else {
      rate = 0;  // derived from the Time column below
    }
  }
  file.units = header.count("Units") ? header["Units"] : "";
  if (file.units.empty()) {
    file.units = "mm";
    note("Units missing; millimetres assumed");
  }
  auto per_metre = units_per_metre(file.units);
  if (!per_metre) return make_error(where(lines[2]) + ": Units: " + per_metre.message());

  // Labels: line 4 holds "Frame# Time" then each name followed by two empty fields.
  const auto label_fields = split_fields(lines[3].text);
  std::vector<std::string> labels;
  for (std::size_t i = 2; i < label_fields.size(); i += 3) {
    labels.emplace_back(label_fields[i]);
  }
  while (!labels.empty() && labels.back().empty()) labels.pop_back();

  // Data starts after the X1 Y1 Z1 line, skipping blank lines.
  std::size_t first_data = 4;
  if (lines.size() > 4) {
    const auto axis_fields = split_fields(lines[4].text);
    const bool axis_line = std::any_of(axis_fields.begin(), axis_fields.end(), [](auto f) {
      return !f.empty() && (f[0] == 'X' || f[0] == 'x');
    });
    if (axis_line) first_data = 5;
  }

  struct Row {
    std::vector<std::string_view> fields;
    const Line* line;
  };
  std::vector<Row> rows;
  for (std::size_t i = first_data; i < lines.size(); ++i) {
    if (trim(lines[i].text).empty()) continue;
    rows.push_back({split_fields(lines[i].text), &lines[i]});
  }

  std::size_t data_markers = 0;
  for (const Row& row : rows) {
    if (row.fields.size() > 2) data_markers = std::max(data_markers, (row.fields.size() - 1) / 3);
  }
  // NumMarkers and NumFrames only inform notes; compared as doubles, so no value is cast.
  double header_markers = 0;
  std::size_t markers = std::max(labels.size(), data_markers);
  if (header_number("NumMarkers", header_markers) &&
      header_markers != static_cast<double>(labels.size())) {
    note("header NumMarkers " + format_number(header_markers) + " but " +
         std::to_string(labels.size()) + " marker names");
  }
  if (data_markers > labels.size()) {
    // Check the extra columns hold data at all; pure trailing empties are ignored.
    bool extra_data = false;
    for (const Row& row : rows) {
      for (std::size_t c = 2 + 3 * labels.size(); c < row.fields.size(); ++c) {
        if (!row.fields[c].empty()) extra_data = true;
      }
    }
    if (extra_data) {
      note("data rows hold " + std::to_string(data_markers) + " markers but only " +
           std::to_string(labels.size()) + " are named; the rest are named M<n>");
    } else {
      markers = labels.size();
    }
  }
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i].empty()) {
      labels[i] = "M" + std::to_string(i + 1);
      note("marker " + std::to_string(i + 1) + " has no name; named " + labels[i]);
    }
  }
  while (labels.size() < markers) labels.push_back("M" + std::to_string(labels.size() + 1));
  if (markers == 0) return make_error(name + ": no markers");

  // A final row cut short with no newline after it is a truncated file, not an occlusion (real
  // files end every row, short or not, with a newline).
  if (!rows.empty() && !ends_with_newline && rows.back().fields.size() < 2 + 3 * markers) {
    const auto& last = rows.back();
    return make_error(
        where(*last.line) + " (frame " + std::string(last.fields.empty() ? "?" : last.fields[0]) +
        "): truncated: the file ends inside the row (" + std::to_string(last.fields.size()) +
        " of " + std::to_string(2 + 3 * markers) + " fields, no newline)");
  }

  const auto samples = checked_mul(rows.size(), markers);
  if (!samples || *samples / kMaxSamplesPerByte > text.size()) {
    return make_error(name + ": " + std::to_string(rows.size()) + " data rows of " +
                      std::to_string(markers) + " markers is more than a " +
                      std::to_string(text.size()) + "-byte file can hold (at most " +
                      std::to_string(kMaxSamplesPerByte) + " marker samples per byte)");
  }
  MocapTrial& trial = file.trial;
  trial.labels = labels;
  trial.positions.reserve(*samples);
  std::vector<double> frame_numbers;
  std::size_t short_rows = 0, partial_markers = 0, zero_markers = 0;
  const char* axis_name[3] = {"X", "Y", "Z"};
  for (const Row& row : rows) {
    double frame_number = 0, time = kNaN;
    if (row.fields.empty() || !parse_double(row.fields[0], frame_number) ||
        !integer_in_range<std::uint32_t>(frame_number)) {
      return make_error(where(*row.line) + ": Frame# '" +
                        std::string(row.fields.empty() ? "" : row.fields[0]) +
                        "' is not an integer in 0..4294967295");
    }
    const std::string frame_text = "frame " + format_number(frame_number);
    if (row.fields.size() > 1 && !row.fields[1].empty() && !parse_double(row.fields[1], time)) {
      return make_error(where(*row.line) + " (" + frame_text + "): Time '" +
                        std::string(row.fields[1]) + "' is not a number");
    }
    if (row.fields.size() < 2 + 3 * markers) ++short_rows;
    for (std::size_t m = 0; m < markers; ++m) {
      double xyz[3];
      int present = 0;
      for (int a = 0; a < 3; ++a) {
        const std::size_t c = 2 + 3 * m + static_cast<std::size_t>(a);
        xyz[a] = kNaN;
        if (c >= row.fields.size() || row.fields[c].empty()) continue;
        if (!parse_double(row.fields[c], xyz[a])) {
          return make_error(where(*row.line) + " (" + frame_text + "): marker '" + labels[m] +
                            "' " + axis_name[a] + " '" + std::string(row.fields[c]) +
                            "' is not a number");
        }
        if (std::isfinite(xyz[a])) ++present;
      }
      // Exactly (0, 0, 0) is how OpenSim and several Vicon exporters write an unseen marker; no
      // real marker sits exactly on the capture volume's origin.
      const bool zero_triple = present == 3 && xyz[0] == 0 && xyz[1] == 0 && xyz[2] == 0;
      if (zero_triple) ++zero_markers;
      if (present != 3 || zero_triple) {
        if (present > 0 && present < 3) ++partial_markers;
        trial.positions.emplace_back(kNaN, kNaN, kNaN);
      } else {
        trial.positions.emplace_back(xyz[0] / *per_metre, xyz[1] / *per_metre, xyz[2] / *per_metre);
      }
    }
    frame_numbers.push_back(frame_number);
    trial.times.push_back(time);
  }
  if (trial.times.empty()) return make_error(name + ": no data rows");
  if (short_rows > 0) {
    note(std::to_string(short_rows) + " rows have fewer fields than " + std::to_string(markers) +
         " markers need; the missing markers are unseen");
  }
  if (zero_markers > 0) {
    note(std::to_string(zero_markers) +
         " marker samples are exactly 0, 0, 0 (an exporter's mark for unseen); read as unseen");
  }
  if (partial_markers > 0) {
    note(std::to_string(partial_markers) +
         " marker samples have only some of X, Y, Z; treated as unseen");
  }

  double header_frames = 0;
  if (header_number("NumFrames", header_frames) &&
      header_frames != static_cast<double>(trial.times.size())) {
    note("header NumFrames " + format_number(header_frames) + " but " +
         std::to_string(trial.times.size()) + " data rows");
  }
  bool frames_contiguous = true;
  for (std::size_t f = 1; f < frame_numbers.size(); ++f) {
    if (frame_numbers[f] != frame_numbers[f - 1] + 1) frames_contiguous = false;
  }
  if (!frames_contiguous) note("Frame# column is not contiguous");
  trial.first_frame = *integer_in_range<std::uint32_t>(frame_numbers[0]);  // checked per row

  // Times: the Time column when it is complete and increasing; otherwise from the frame numbers.
  bool times_ok = true;
  for (std::size_t f = 0; f < trial.times.size(); ++f) {
    if (!std::isfinite(trial.times[f]) || (f > 0 && !(trial.times[f] > trial.times[f - 1]))) {
      times_ok = false;
    }
  }
  if (rate <= 0) {
    if (times_ok && trial.times.size() > 1) {
      rate = static_cast<double>(trial.times.size() - 1) / (trial.times.back() - trial.times[0]);
      note("no frame rate in the header; " + format_number(rate) + " Hz from the Time column");
    } else {
      return make_error(name + ": no frame rate in the header and no usable Time column");
    }
  }
  trial.rate_hz = rate;
  if (!times_ok) {
    note("Time column incomplete or not increasing; times from Frame# and the rate");
    for (std::size_t f = 0; f < trial.times.size(); ++f) {
      trial.times[f] = (frame_numbers[f] - 1) / rate;
    }
    for (std::size_t f = 1; f < trial.times.size(); ++f) {
      if (!(trial.times[f] > trial.times[f - 1])) {
        return make_error(where(*rows[f].line) + ": frame numbers do not increase");
      }
    }
  }
  if (auto ok = validate(trial); !ok) return make_error(name + ": " + ok.message());
  return file;
}

}  // namespace

Result<MocapFile> parse_trc(std::string_view text, const std::string& name) {
  try {
    return parse_trc_unguarded(text, name);
  } catch (const std::exception& e) {  // std::bad_alloc: sizes are bounded, but nothing escapes
    return make_error(name + ": cannot read TRC: " + e.what());
  }
}

Result<MocapFile> read_trc(const std::string& path) {
  auto text = read_file_bounded(path, kMaxDataFileBytes);
  if (!text) return text.error();
  return parse_trc(*text, path);
}

std::string format_trc(const MocapTrial& trial, std::string_view file_name,
                       std::string_view units) {
  const double per_metre = units_per_metre(units).ok() ? *units_per_metre(units) : 1000.0;
  std::string out;
  out += "PathFileType\t4\t(X/Y/Z)\t" + std::string(file_name) + "\n";
  out +=
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
      "OrigNumFrames\n";
  const std::string rate = format_number(trial.rate_hz);
  out += rate + "\t" + rate + "\t" + std::to_string(trial.frame_count()) + "\t" +
         std::to_string(trial.marker_count()) + "\t" + std::string(units) + "\t" + rate + "\t" +
         std::to_string(trial.first_frame) + "\t" + std::to_string(trial.frame_count()) + "\n";
  out += "Frame#\tTime";
  for (const std::string& label : trial.labels) out += "\t" + label + "\t\t";
  out += "\n\t";
  for (std::size_t m = 1; m <= trial.marker_count(); ++m) {
    const std::string n = std::to_string(m);
    out += "\tX" + n + "\tY" + n + "\tZ" + n;
  }
  out += "\n\n";
  for (std::size_t f = 0; f < trial.frame_count(); ++f) {
    out += std::to_string(trial.first_frame + f);
    out += '\t';
    out += format_number(trial.times[f]);
    for (std::size_t m = 0; m < trial.marker_count(); ++m) {
      const Eigen::Vector3d& p = trial.at(f, m);
      if (!marker_seen(p)) {
        out += "\t\t\t";
        continue;
      }
      for (int a = 0; a < 3; ++a) {
        out += '\t';
        out += format_number(p[a] * per_metre);
      }
    }
    out += "\n";
  }
  return out;
}

Status write_trc(const std::string& path, const MocapTrial& trial, std::string_view units) {
  STEPMAP_TRY(validate(trial));
  STEPMAP_TRY(units_per_metre(units));
  // The header names the file as it will be called, not the temporary it is written under.
  return write_text_atomically(
      path, format_trc(trial, std::filesystem::path(path).filename().string(), units));
}

Result<MocapFile> read_mocap(const std::string& path) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".trc") return read_trc(path);
  if (ext == ".c3d") return read_c3d(path);
  return make_error(path + ": unknown motion-capture format (expected .trc or .c3d)");
}

Status write_mocap(const std::string& path, const MocapTrial& trial) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".trc") return write_trc(path, trial);
  if (ext == ".c3d") return write_c3d(path, trial);
  return make_error(path + ": unknown motion-capture format (expected .trc or .c3d)");
}

}  // namespace stepmap
