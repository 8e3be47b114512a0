#include "apps/replay_frame.h"

#include <spdlog/spdlog.h>

namespace stepmap::apps {

FrameFate map_or_skip(mapping::MapBuilder& maps, const mapping::MapFrame& frame,
                      const mapping::MapRequest& want) {
  const Status s = maps.update(frame, want);
  if (s) return FrameFate::Mapped;
  if (maps.device_lost()) {
    spdlog::error("frame {}: {}", frame.index, s.message());
    return FrameFate::Lost;
  }
  spdlog::warn("frame {}: {}; skipped", frame.index, s.message());
  return FrameFate::Skipped;
}

}  // namespace stepmap::apps
