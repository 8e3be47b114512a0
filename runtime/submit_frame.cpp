#include "stepmap/runtime/submit_frame.h"

namespace stepmap::vk {

Result<FrameStats> submit_frame(FrameRecorder& rec,
                                const std::function<Status(FrameRecorder&)>& record) {
  Status s = rec.begin();
  if (s.ok()) s = record(rec);
  if (!s.ok()) {
    rec.discard();
    return s.error();
  }
  return rec.submit_and_wait();
}

}  // namespace stepmap::vk
