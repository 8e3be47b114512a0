#include "stepmap/apps/warp_demo_device.h"

#include <utility>

namespace stepmap::apps {

Status WarpDemoDevice::open(const std::string& selector, bool validate, const CameraModel& camera,
                            const GridSpec& grid) {
  vk::ContextOptions copts;
  copts.device_selector = selector;
  copts.validation = validate ? vk::Validation::Required : vk::Validation::Off;
  auto c = vk::Context::create(copts);
  if (!c) return c.error();
  ctx_.emplace(std::move(c.value()));
  auto m = kernels::DeviceFloorMosaic::create(*ctx_, grid);
  auto r = vk::FrameRecorder::create(*ctx_);
  if (!m || !r) return make_error(!m ? m.message() : r.message());
  device_mosaic_.emplace(std::move(m.value()));
  recorder_.emplace(std::move(r.value()));
  auto k = kernels::WarpGroundKernel::create(*ctx_, camera, *device_mosaic_);
  if (!k) return k.error();
  kernel_.emplace(std::move(k.value()));
  Status s = recorder_->begin();
  if (s) s = device_mosaic_->record_clear(*recorder_);
  if (s)
    s = recorder_->submit_and_wait().ok() ? ok_status() : make_error("clearing the mosaic failed");
  return s;
}

Status WarpDemoDevice::warp(const ImageRGB8& image, const Pose& T_world_cam, std::uint32_t frame,
                            bool download, double& gpu_ms, std::uint64_t& bytes_up) {
  Status status = recorder_->begin();
  if (status) status = kernel_->record(*recorder_, image, T_world_cam, frame);
  if (status && download) status = device_mosaic_->record_download(*recorder_);
  if (status) {
    auto stats = recorder_->submit_and_wait();
    if (!stats) {
      status = stats.error();
    } else {
      gpu_ms += stats->gpu_ms;
      bytes_up += stats->bytes_host_to_device;
    }
  } else {
    recorder_->discard();  // none of the refused frame runs
  }
  return status;
}

}  // namespace stepmap::apps
