#pragma once
// One recorded frame into a MapBuilder, as the commands that replay a recording take it: a frame
// the builder refuses is skipped with a warning (the maps are as they were), a lost device ends
// the replay with an error. Both on standard error, naming the frame.
#include "mapping/map_builder.h"

namespace stepmap::apps {

enum class FrameFate { Mapped, Skipped, Lost };

FrameFate map_or_skip(mapping::MapBuilder& maps, const mapping::MapFrame& frame,
                      const mapping::MapRequest& want = {});

}  // namespace stepmap::apps
