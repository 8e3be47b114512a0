#pragma once
// Optical motion-capture trials (marker trajectories) and their two file formats: Motion
// Analysis .trc (text) and .c3d (binary). Positions are held in metres in the world (mocap) frame;
// a marker not seen in a frame is NaN in all three coordinates. Readers are defensive: real files
// disagree with their own headers, and what a reader found and worked around is returned as notes
// rather than silently absorbed.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap {

struct MocapTrial {
  double rate_hz = 0;                      // frames per second
  std::uint32_t first_frame = 1;           // the file's number for frame 0 (TRC Frame#, C3D header)
  std::vector<std::string> labels;         // one per marker
  std::vector<double> times;               // seconds, one per frame
  std::vector<Eigen::Vector3d> positions;  // frame-major: [frame * markers + marker], metres

  std::size_t frame_count() const { return times.size(); }
  std::size_t marker_count() const { return labels.size(); }
  const Eigen::Vector3d& at(std::size_t frame, std::size_t marker) const {
    return positions[frame * labels.size() + marker];
  }
  Eigen::Vector3d& at(std::size_t frame, std::size_t marker) {
    return positions[frame * labels.size() + marker];
  }
  // Index of a label, or -1.
  int marker_index(std::string_view label) const;
};

bool marker_seen(const Eigen::Vector3d& p);

// A reader's result: the trial, the length unit the file used, and what was found on the way
// (header fields that disagree with the data, gaps, repaired rows).
struct MocapFile {
  MocapTrial trial;
  std::string units;  // as written in the file: "mm", "m", "cm"
  std::vector<std::string> notes;
};

// Units per metre for "mm" (1000), "cm" (100), "m" (1), case-insensitive; an error names the
// unknown unit. Readers divide by it (correctly rounded) rather than multiply by its inverse.
Result<double> units_per_metre(std::string_view units);

// Checks that sizes agree and times increase; names the first offending frame.
Status validate(const MocapTrial& trial);

struct MarkerGaps {
  std::size_t missing_frames = 0;  // frames where the marker was not seen
  std::size_t gaps = 0;            // runs of consecutive missing frames
  std::size_t longest_gap = 0;     // frames
};
std::vector<MarkerGaps> marker_gaps(const MocapTrial& trial);

// --- Motion Analysis .trc ---------------------------------------------------------------------
Result<MocapFile> read_trc(const std::string& path);
Result<MocapFile> parse_trc(std::string_view text, const std::string& name);
// Writes tab-separated TRC in `units` (mm by default), 6 decimals; unseen markers as empty fields.
Status write_trc(const std::string& path, const MocapTrial& trial, std::string_view units = "mm");
std::string format_trc(const MocapTrial& trial, std::string_view file_name,
                       std::string_view units = "mm");

// --- C3D ----------------------------------------------------------------------------------------
enum class C3dProcessor : std::uint8_t { kIntel = 84, kDec = 85, kMips = 86 };

Result<MocapFile> read_c3d(const std::string& path);
Result<MocapFile> parse_c3d(std::span<const std::uint8_t> bytes, const std::string& name);

struct C3dWriteOptions {
  C3dProcessor processor = C3dProcessor::kIntel;
  bool float_data = true;      // false: scaled 16-bit integers
  double integer_scale = 0.1;  // units per count for integer data
  std::string units = "mm";
};
// Points only (no analog channels); unseen markers carry residual -1.
Result<std::vector<std::uint8_t>> encode_c3d(const MocapTrial& trial,
                                             const C3dWriteOptions& options = {});
Status write_c3d(const std::string& path, const MocapTrial& trial,
                 const C3dWriteOptions& options = {});

// Reads either format by extension (.trc / .c3d, case-insensitive).
Result<MocapFile> read_mocap(const std::string& path);
Status write_mocap(const std::string& path, const MocapTrial& trial);

}  // namespace stepmap
