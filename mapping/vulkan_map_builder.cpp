// The vulkan backend of MapBuilder: every path's kernels of a frame in one command buffer and
// one submit, the maps resident on the device, only what was asked for downloaded. A frame that
// any kernel refuses is discarded unsubmitted, so no map sees half of it.
#include <algorithm>
#include <optional>

#include "stepmap/mapping/camera_path.h"
#include "stepmap/mapping/depth_path.h"
#include "stepmap/mapping/map_builder.h"
#include "stepmap/runtime/context.h"

namespace stepmap::mapping {

namespace {

class VulkanMapBuilder final : public MapBuilder {
 public:
  VulkanMapBuilder(const MapSettings& s, std::optional<vk::Context> owned, const vk::Context* ctx)
      : MapBuilder(s), owned_(std::move(owned)), ctx_(owned_ ? &*owned_ : ctx) {}

  Status build() {
    if (!settings_.cameras.empty()) {
      auto camera = VulkanCameraPath::create(*ctx_, settings_);
      if (!camera) return camera.error();
      camera_ = std::move(*camera);
    }
    if (!settings_.ranges.empty()) {
      auto depth = VulkanDepthPath::create(*ctx_, settings_);
      if (!depth) return depth.error();
      depth_ = std::move(*depth);
    }
    // A timestamp pair per dispatch: the segmentation's four and a warp per camera, two per
    // range sensor and the median, with room to spare.
    const auto dispatches = static_cast<std::uint32_t>(
        std::max<std::size_t>(64, 8 + settings_.cameras.size() + 2 * settings_.ranges.size()));
    auto rec = vk::FrameRecorder::create(*ctx_, dispatches);
    if (!rec) return rec.error();
    rec_.emplace(std::move(*rec));
    STEPMAP_TRY(rec_->begin());
    Status s = camera_ ? camera_->record_clear(*rec_) : ok_status();
    if (s && depth_) s = depth_->record_clear(*rec_);
    return s ? submit({}, nullptr) : discard(s);
  }

  Status update(const MapFrame& frame, const MapRequest& want) override {
    if (lost_) return lost_error();
    STEPMAP_TRY(check_shapes(frame));
    STEPMAP_TRY(rec_->begin());
    Status s = camera_ ? camera_->record(*rec_, frame) : ok_status();
    if (s && depth_) s = depth_->record(*rec_, frame, want);
    if (s) s = record_downloads(want);
    return s ? submit(want, &frame) : discard(s);
  }

  Status fetch(const MapRequest& want) override {
    if (lost_) return lost_error();
    STEPMAP_TRY(rec_->begin());
    const Status s = record_downloads(want);
    return s ? submit(want, nullptr) : discard(s);
  }

  std::string label() const override { return "vulkan on " + ctx_->device_label(); }
  MapTraffic traffic() const override { return traffic_; }
  const vk::FrameStats& last_frame() const override { return last_; }
  std::uint64_t validation_errors() const override { return ctx_->validation_errors(); }
  bool device_lost() const override { return lost_; }

 private:
  Status record_downloads(const MapRequest& want) {
    if (camera_) STEPMAP_TRY(camera_->record_download(*rec_, want));
    if (depth_) STEPMAP_TRY(depth_->record_download(*rec_, want));
    return ok_status();
  }

  static Status lost_error() {
    return make_error("the device failed on an earlier frame; the maps are no longer known");
  }

  Status discard(const Status& why) {
    rec_->discard();
    return why;
  }

  Status submit(const MapRequest& want, const MapFrame* frame) {
    auto stats = rec_->submit_and_wait();
    if (!stats) {
      lost_ = true;
      return make_error("the device failed: " + stats.message());
    }
    if (frame) {
      traffic_.bytes_up += stats->bytes_host_to_device;
      traffic_.bytes_down += stats->bytes_device_to_host;
    }
    last_ = std::move(*stats);
    if (camera_) camera_->read(want, out_);
    if (depth_) depth_->read(want, frame, out_);
    return ok_status();
  }

  std::optional<vk::Context> owned_;
  const vk::Context* ctx_;
  std::unique_ptr<VulkanCameraPath> camera_;
  std::unique_ptr<VulkanDepthPath> depth_;
  std::optional<vk::FrameRecorder> rec_;
  MapTraffic traffic_;
  bool lost_ = false;
  vk::FrameStats last_{};
};

Result<std::unique_ptr<MapBuilder>> make(const MapSettings& settings,
                                         std::optional<vk::Context> owned, const vk::Context* ctx) {
  auto s = checked_settings(settings);
  if (!s) return s.error();
  auto builder = std::make_unique<VulkanMapBuilder>(*s, std::move(owned), ctx);
  STEPMAP_TRY(builder->build());
  return std::unique_ptr<MapBuilder>(std::move(builder));
}

}  // namespace

Result<std::unique_ptr<MapBuilder>> create_vulkan_map_builder(const vk::Context& ctx,
                                                              const MapSettings& settings) {
  return make(settings, std::nullopt, &ctx);
}

Result<std::unique_ptr<MapBuilder>> create_owned_vulkan_map_builder(const MapSettings& settings) {
  auto s = checked_settings(settings);
  if (!s) return s.error();
  vk::ContextOptions options;
  options.device_selector = settings.device;
  options.validation = settings.validate ? vk::Validation::Required : vk::Validation::Off;
  auto ctx = vk::Context::create(options);
  if (!ctx) return ctx.error();
  return make(*s, std::move(*ctx), nullptr);
}

}  // namespace stepmap::mapping
