// `stepmap mocap info` and `stepmap mocap convert`: a motion-capture file's contents, and its
// conversion between C3D, TRC and CSV.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <string>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/core/mocap.h"

namespace stepmap::apps {

int run_mocap_info(const std::string& path) {
  auto file = read_mocap(path);
  if (!file) {
    spdlog::error("{}", file.message());
    return kExitUsage;
  }
  const MocapTrial& t = file->trial;
  std::printf(
      "%s\n  rate %.6g Hz, %zu frames from frame %u (%.4f s to %.4f s), %zu markers, units %s\n",
      path.c_str(), t.rate_hz, t.frame_count(), t.first_frame, t.times.front(), t.times.back(),
      t.marker_count(), file->units.c_str());
  const auto gaps = marker_gaps(t);
  std::size_t missing = 0;
  for (std::size_t m = 0; m < t.marker_count(); ++m) {
    missing += gaps[m].missing_frames;
    std::printf("  %-16s", t.labels[m].c_str());
    if (gaps[m].missing_frames == 0) {
      std::printf(" complete\n");
    } else {
      std::printf(" %zu frames unseen in %zu gaps (longest %zu)\n", gaps[m].missing_frames,
                  gaps[m].gaps, gaps[m].longest_gap);
    }
  }
  std::printf("  %zu marker samples unseen of %zu\n", missing, t.frame_count() * t.marker_count());
  for (const auto& n : file->notes) std::printf("  note: %s\n", n.c_str());
  return kExitOk;
}

int run_mocap_convert(const std::string& in, const std::string& out) {
  // The output's format from its name, before the input is read.
  std::string ext = std::filesystem::path(out).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".trc" && ext != ".c3d") {
    spdlog::error("{}: unknown motion-capture format (expected .trc or .c3d)", out);
    return kExitUsage;
  }
  auto file = read_mocap(in);
  if (!file) {
    spdlog::error("{}", file.message());
    return kExitUsage;
  }
  for (const auto& n : file->notes) spdlog::warn("{}: {}", in, n);
  if (auto ok = write_mocap(out, file->trial); !ok) {
    spdlog::error("{}", ok.message());
    return kExitEnvironment;
  }
  std::printf("wrote %s: %zu frames, %zu markers\n", out.c_str(), file->trial.frame_count(),
              file->trial.marker_count());
  return kExitOk;
}

}  // namespace stepmap::apps
