#pragma once
// The parameters conformance cases share, to and from a case file's number lists: a camera, a
// pose, a grid, robot boxes. Reading validates what it builds (a replayed file is input from
// outside), and every error names the parameter.
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/conformance/case_file.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/grid_spec.h"
#include "stepmap/core/pose.h"
#include "stepmap/core/robot_body.h"

namespace stepmap::conformance {

void put_camera(CaseFile& file, const std::string& name, const CameraModel& camera);
Result<CameraModel> get_camera(const CaseFile& file, const std::string& name);

void put_pose(CaseFile& file, const std::string& name, const Pose& pose);
Result<Pose> get_pose(const CaseFile& file, const std::string& name);

// A replayed grid holds at most this many cells (1024 x 1024; the suite's largest is 640 x 640),
// so a small file cannot make a case much larger than the suite's own.
inline constexpr std::size_t kMaxCaseCells = std::size_t{1} << 20;
void put_grid(CaseFile& file, const std::string& name, const GridSpec& grid);
Result<GridSpec> get_grid(const CaseFile& file, const std::string& name);

// Up to kMaxBoxes boxes, 20 numbers each (pose, size, marker).
inline constexpr std::size_t kMaxBoxes = 64;
void put_boxes(CaseFile& file, const std::string& name, const std::vector<BodyBox>& boxes);
Result<std::vector<BodyBox>> get_boxes(const CaseFile& file, const std::string& name);

// A whole number in [lo, hi] from a one-number parameter.
Result<std::uint32_t> get_count(const CaseFile& file, const std::string& name, std::uint32_t lo,
                                std::uint32_t hi);

}  // namespace stepmap::conformance
