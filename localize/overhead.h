#pragma once
// Footstep localization from an overhead camera (paper 001, sections IV-B and IV-C): the three
// dark markers on the robot's head in the ceiling camera's image, their floor positions corrected
// for parallax (eq. 5), the head's position and heading from them (eq. 4), and both feet from the
// head through the leg chain and the joint encoders (eqs. 6-7), with a correction for what the
// model gets wrong (the real robot's compliance) calibrated from trials with known truth.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/core/camera.h"
#include "stepmap/core/colour_classes.h"
#include "stepmap/core/image.h"
#include "stepmap/core/kinematics.h"
#include "stepmap/core/pose.h"

namespace stepmap::localize {

// A fixed camera over the floor: intrinsics and T_world_cam (from `stepmap calibrate floor`).
// Its height H is the translation's z, its floor projection C the translation's x, y.
struct OverheadCamera {
  CameraModel camera;
  Pose T_world_cam = Pose::Identity();
};
Status validate(const OverheadCamera& camera);  // a camera that looks down from above the floor

// The floor point p4 (z = 0) on the ray through a raw (distorted) pixel; an error for a ray that
// does not reach the floor.
Result<Eigen::Vector2d> floor_point(const OverheadCamera& camera, const Eigen::Vector2d& pixel);

// Eq. 5 as the geometry of paper 001's Fig. 6: a point at height h seen at floor point p4 lies
// on the ray from the camera centre (C, H), so its floor position is p = C + (1 - h/H)(p4 - C).
Eigen::Vector2d parallax_corrected(const OverheadCamera& camera, const Eigen::Vector2d& p4,
                                   double h);

struct MarkerDetectOptions {
  // A marker pixel is dark and neutral: mean of R, G, B at most max_grey, and max - min channel
  // at most max_chroma (the blue box's shaded sides are dark but saturated).
  double max_grey = 70;
  double max_chroma = 40;
  std::size_t min_pixels = 4;    // smaller dark specks are noise
  std::size_t max_pixels = 800;  // larger dark regions are not markers
  // The layout match: RMS distance of the fitted markers from their observed floor positions,
  // and the relative error of each marker's area, above which a set of blobs is not the head.
  double max_layout_rms_m = 0.006;
  double max_area_error = 0.5;
};

// A dark blob of the image: its intensity-weighted centroid (sub-pixel, raw image coordinates,
// pixel centres at integers), weighted area in pixels, and whether it touches the image border.
struct DarkBlob {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double area_px = 0;
  std::size_t pixels = 0;
  bool at_border = false;
};
std::vector<DarkBlob> find_dark_blobs(const ImageRGB8& image, const MarkerDetectOptions& options);

// The head seen from above: marks 1, 2, 3 (the chain's head_markers in order: front, rear left,
// rear right; paper 001 names the rear ones 1 and 3 and the front one 2), their pixels and
// parallax-corrected floor positions, and the head's floor pose from them.
struct HeadSighting {
  std::array<Eigen::Vector2d, 3> pixel{};
  std::array<Eigen::Vector2d, 3> floor{};  // at the markers' height, corrected (eq. 5)
  double x = 0, y = 0, yaw = 0;            // the head centre and heading
  double layout_rms_m = 0;                 // residual of the layout fit
  std::size_t dark_blobs = 0;              // candidates considered
};

// Finds the three markers and the head pose, given the height of the head's centre (the markers
// lie on its top face; `parallax` false takes the identified markers where their rays meet the
// floor, as without eq. 5, to show what the correction is worth). The head pose
// is the least-squares rigid fit of the marker layout to the three floor positions: with three
// markers of this layout it is eq. 4 (midpoint of marks 1 and 3, heading toward mark 2) shifted
// to the head's centre, and uses every marker equally. Frames with no, one or two markers, a
// marker cut by the image edge, or blobs that do not match the layout or match it two ways, are
// refused with the reason.
Result<HeadSighting> locate_head(const ImageRGB8& image, const OverheadCamera& camera,
                                 const KinematicChain& chain, double head_height,
                                 const MarkerDetectOptions& options = {}, bool parallax = true);

// The head centre's height over the floor with the support sole flat on it, from the support
// leg's angles (pelvis upright, as at the footstep-gesture transition).
double head_height_over_support(const KinematicChain& chain, const LegAngles& support_leg,
                                bool left_support);

// The legs' angles of the standing posture (both soles flat, side by side at stance_width, the
// pelvis at its nominal height): the chain when no encoder angles are given.
Result<std::array<LegAngles, 2>> standing_posture(const KinematicChain& chain, double stance_width);

struct FootPoses {
  Pose left = Pose::Identity(), right = Pose::Identity();  // sole centres, T_world_foot
};

// Eqs. 6-7 with the chain's real joint axes: the pelvis under the level head, then each sole
// through its leg's angles.
FootPoses feet_from_head(const KinematicChain& chain, const Pose& T_world_head,
                         const LegAngles& left, const LegAngles& right);

// The correction for the model's error at the transition (the paper corrects G and L for the
// robot's stiffness): per support foot, each foot's mean offset in the head frame (dx, dy) and
// heading (dyaw) between the truth and the chain's estimate, over calibration trials.
struct FootCorrection {
  // [support: 0 left, 1 right][foot: 0 left, 1 right] = (dx, dy, dyaw)
  std::array<std::array<Eigen::Vector3d, 2>, 2> offset{};
  std::array<std::size_t, 2> trials{};
};

struct CorrectionSample {
  bool left_support = true;
  Pose T_world_head = Pose::Identity();  // the estimate the feet were computed from
  FootPoses estimate, truth;
};
Result<FootCorrection> fit_foot_correction(const std::vector<CorrectionSample>& samples);
FootPoses apply_correction(const FootCorrection& correction, bool left_support,
                           const Pose& T_world_head, const FootPoses& feet);
Status write_foot_correction(const std::string& path, const FootCorrection& correction);
Result<FootCorrection> read_foot_correction(const std::string& path);

// The whole localization of one overhead frame: the head height from the support leg, the
// markers and the head pose, then both feet, corrected when a correction is given.
struct StanceOptions {
  bool parallax = true;                        // eq. 5; false: the markers taken at the floor
  const FootCorrection* correction = nullptr;  // none: the chain's estimate as it is
  MarkerDetectOptions markers;
};
struct StanceEstimate {
  HeadSighting sighting;
  Pose T_world_head = Pose::Identity();  // level, at the height from the support leg
  FootPoses feet;
  bool left_support = true;
  double head_height = 0;
};
Result<StanceEstimate> localize_stance(const ImageRGB8& image, const OverheadCamera& camera,
                                       const KinematicChain& chain,
                                       const std::array<LegAngles, 2>& legs, bool left_support,
                                       const StanceOptions& options = {});

// The world from above (paper 001's Fig. 13): a coloured object (the red ball that is the
// target, the blue box that is the obstacle) as the largest blob of its colour class, its
// centroid taken to the floor through eq. 5 at the height of the point the centroid sees (a
// ball's centre: its radius).
struct ObjectSighting {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector2d floor = Eigen::Vector2d::Zero();
  std::size_t pixels = 0;
  double area_m2 = 0;  // the blob's area at `height`
};
Result<ObjectSighting> locate_colour_object(const ImageRGB8& image, const OverheadCamera& camera,
                                            const ColourClass& colour, double height,
                                            std::size_t min_pixels = 12);
// The overhead scene's target (red: V >= 170) and obstacle (blue: U >= 150, V <= 125) classes,
// broad enough for their shaded sides; `stepmap segment learn` gives tighter ones.
std::vector<ColourClass> overhead_colour_classes();

}  // namespace stepmap::localize
