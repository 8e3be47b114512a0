// The reference backend of MapBuilder: the same paths through the scalar oracles of reference/,
// on the host. A frame is checked whole before any map changes.
#include <optional>

#include "stepmap/mapping/camera_path.h"
#include "stepmap/mapping/depth_path.h"
#include "stepmap/mapping/map_builder.h"

namespace stepmap::mapping {

namespace {

class ReferenceMapBuilder final : public MapBuilder {
 public:
  explicit ReferenceMapBuilder(const MapSettings& s) : MapBuilder(s) {
    if (!settings_.cameras.empty()) camera_.emplace(settings_);
    if (!settings_.ranges.empty()) depth_.emplace(settings_);
  }

  Status update(const MapFrame& frame, const MapRequest& want) override {
    STEPMAP_TRY(check_shapes(frame));
    if (depth_) STEPMAP_TRY(depth_->check(frame));
    // The camera path refuses a bad image with the mosaic untouched; nothing after it fails.
    if (camera_) STEPMAP_TRY(camera_->apply(frame));
    if (depth_) depth_->apply(frame);
    read(want, &frame);
    return ok_status();
  }

  Status fetch(const MapRequest& want) override {
    read(want, nullptr);
    return ok_status();
  }

  std::string label() const override { return "reference (scalar, CPU)"; }

 private:
  void read(const MapRequest& want, const MapFrame* frame) {
    if (camera_) camera_->read(want, out_);
    if (depth_) depth_->read(want, frame, out_);
  }

  std::optional<ReferenceCameraPath> camera_;
  std::optional<ReferenceDepthPath> depth_;
};

}  // namespace

Result<std::unique_ptr<MapBuilder>> create_reference_map_builder(const MapSettings& settings) {
  auto s = checked_settings(settings);
  if (!s) return s.error();
  return std::unique_ptr<MapBuilder>(new ReferenceMapBuilder(*s));
}

}  // namespace stepmap::mapping
