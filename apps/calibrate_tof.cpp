// `stepmap calibrate tof`: the ToF offset mask from frames of a flat wall.
#include "stepmap/apps/calibrate.h"

#include <spdlog/spdlog.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "stepmap/apps/exit_codes.h"
#include "stepmap/calib/tof_offsets.h"
#include "stepmap/core/atomic_file.h"
#include "stepmap/core/calibration_file.h"
#include "stepmap/core/depth_image.h"
#include "stepmap/core/recording.h"

namespace stepmap::apps {

int run_calibrate_tof(const CalibrateTofOptions& o) {
  auto calibration = read_calibration(o.calib);
  if (!calibration) {
    spdlog::error("{}", calibration.message());
    return kExitUsage;
  }
  auto frames = read_frames_csv((std::filesystem::path(o.frames) / "frames.csv").string());
  if (!frames) {
    spdlog::error("{}", frames.message());
    return kExitUsage;
  }
  std::vector<DepthImage> ranges;
  for (const FrameEntry& f : *frames) {
    const std::string file = (std::filesystem::path(o.frames) / f.files.at(0)).string();
    auto range = read_depth_tiff(file);
    if (!range) {
      spdlog::warn("frame {}: {}; skipped", f.index, range.message());
      continue;
    }
    ranges.push_back(std::move(*range));
  }
  if (ranges.empty()) {  // nothing to calibrate from: the input, not the calibration, failed
    spdlog::error("calibrate tof: none of the {} frames in {} could be read", frames->size(),
                  o.frames);
    return kExitUsage;
  }
  auto mask = calib::estimate_tof_offsets(ranges, calibration->camera, Eigen::Vector3d::UnitZ(),
                                          o.wall_distance);
  if (!mask) {
    spdlog::error("{}", mask.message());
    return kExitNotMet;
  }
  const std::filesystem::path out(o.out);
  const std::string mask_name = out.stem().string() + "_offsets.tiff";
  DepthImage image(calibration->camera.width, calibration->camera.height);
  image.metres = *mask;
  // The mask and the calibration that names it land together: the mask under its temporary
  // name until the calibration is written, so a failure leaves neither (core/atomic_file.h).
  const std::string mask_path = (out.parent_path() / mask_name).string();
  const std::string mask_temporary = temporary_path_for(mask_path);
  if (auto ok = write_depth_tiff(mask_temporary, image); !ok) {
    spdlog::error("{}", ok.message());
    return kExitEnvironment;
  }
  CameraCalibration c = *calibration;
  c.offset_mask = mask_name;
  c.offset_valid_near = std::max(0.0, o.wall_distance - o.interval);
  c.offset_valid_far = o.wall_distance + o.interval;
  Status written = write_calibration(o.out, c);
  std::error_code ec;
  if (written) std::filesystem::rename(mask_temporary, mask_path, ec);
  if (!written || ec) {
    std::filesystem::remove(mask_temporary, ec);
    spdlog::error("{}", written ? mask_path + ": cannot write" : written.message());
    return kExitEnvironment;
  }
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (float v : *mask) {
    if (!std::isfinite(v)) continue;
    sum += v;
    sum2 += v * v;
    ++n;
  }
  std::printf(
      "%zu wall frames; offsets for %zu of %zu pixels, mean %.2f mm, RMS %.2f mm; valid %.2f..%.2f "
      "m\nwrote %s\n",
      ranges.size(), n, mask->size(), n ? 1000 * sum / n : 0.0,
      n ? 1000 * std::sqrt(sum2 / n) : 0.0, c.offset_valid_near, c.offset_valid_far, o.out.c_str());
  return kExitOk;
}

}  // namespace stepmap::apps
