#include "stepmap/apps/replay_frame.h"

#include <spdlog/spdlog.h>

namespace stepmap::apps {

FrameFate map_or_skip(mapping::MapBuilder& maps, const mapping::MapFrame& frame,
                      const mapping::MapRequest& want, ReplayCount& count) {
  const Status s = maps.update(frame, want);
  if (s) {
    count.bytes_up = maps.last_frame().bytes_host_to_device;
    ++count.merged;
    return FrameFate::Mapped;
  }
  if (maps.device_lost()) {
    spdlog::error("frame {}: {}", frame.index, s.message());
    return FrameFate::Lost;
  }
  spdlog::warn("frame {}: {}; skipped", frame.index, s.message());
  ++count.skipped;
  return FrameFate::Skipped;
}

}  // namespace stepmap::apps
