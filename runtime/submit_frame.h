#pragma once
// One frame, start to finish: begin, record with the caller's function, submit and wait. When
// recording fails, the frame is discarded instead (FrameRecorder::discard: none of it runs) and
// the recording's error is returned, so a half-recorded frame never reaches the device.
#include <functional>

#include "stepmap/base/result.h"
#include "stepmap/runtime/frame.h"
#include "stepmap/runtime/frame_stats.h"

namespace stepmap::vk {

Result<FrameStats> submit_frame(FrameRecorder& rec,
                                const std::function<Status(FrameRecorder&)>& record);

}  // namespace stepmap::vk
