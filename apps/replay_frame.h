#pragma once
// One recorded frame into a MapBuilder, as the commands that replay a recording take it: a frame
// the builder refuses is skipped with a warning (the maps are as they were), a lost device ends
// the replay with an error. Both on standard error, naming the frame.
#include <cstddef>
#include <cstdint>

#include "stepmap/mapping/map_builder.h"

namespace stepmap::apps {

// What a replay did with its frames.
struct ReplayCount {
  std::size_t merged = 0, skipped = 0;
  std::uint64_t bytes_up = 0;  // of the last frame mapped
  double seconds = 0;          // the frames and the maps' readback
};

enum class FrameFate { Mapped, Skipped, Lost };

// `frame` into `maps`, counted in `count` (merged with its upload, or skipped).
FrameFate map_or_skip(mapping::MapBuilder& maps, const mapping::MapFrame& frame,
                      const mapping::MapRequest& want, ReplayCount& count);

}  // namespace stepmap::apps
