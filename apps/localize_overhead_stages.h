#pragma once
// The stages of `stepmap localize overhead`, in the order the command runs them: the overhead
// camera with its floor pose, the legs' posture, the stance as JSON, the coloured objects and the
// obstacle map from the depth camera. Each reads only what its options name and returns an error
// naming the file or option that was wrong; none logs an error or exits (a colour object that is
// not found is a warning and a null in the JSON).
#include <array>
#include <nlohmann/json.hpp>

#include "stepmap/apps/overhead.h"
#include "stepmap/base/result.h"
#include "stepmap/core/image.h"
#include "stepmap/core/kinematics.h"
#include "stepmap/core/occupancy_grid.h"
#include "stepmap/core/robot_model.h"
#include "stepmap/localize/overhead.h"

namespace stepmap::apps {

// The overhead camera with its floor pose: the calibration's own, or --floor's.
Result<localize::OverheadCamera> overhead_camera(const LocalizeOverheadOptions& o);

// The legs' angles and the support foot: from robot.csv at --time, or the standing posture.
struct OverheadPosture {
  std::array<LegAngles, 2> legs{};
  bool left_support = true;
};
Result<OverheadPosture> overhead_posture(const LocalizeOverheadOptions& o, const RobotModel& robot);

// The stance estimate as the command prints it: head, feet, stance, the markers and how the
// posture was known.
nlohmann::json stance_json(const localize::StanceEstimate& e, const LocalizeOverheadOptions& o,
                           bool left_support, bool corrected);

// The target and the obstacle from their colours, into `out` (null where not found).
Status locate_overhead_objects(const LocalizeOverheadOptions& o, const ImageRGB8& image,
                               const localize::OverheadCamera& camera, nlohmann::json& out);

// The obstacle map from --depth, the robot's own body (where the localization puts it) left
// out; its figures into `out`.
Result<OccupancyGrid> localized_obstacle_map(const LocalizeOverheadOptions& o,
                                             const RobotModel& robot,
                                             const localize::StanceEstimate& e,
                                             const OverheadPosture& p, nlohmann::json& out);

}  // namespace stepmap::apps
