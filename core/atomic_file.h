#pragma once
// Files written whole or not at all. The bytes go to a temporary file beside the target,
// STEM.partial-PID.EXT (the extension kept, for writers that pick a format by it), which is
// renamed onto the target only when the write succeeded. A failed write removes the temporary
// and leaves the target as it was: absent, or an earlier whole file. A process killed mid-write
// leaves at most the temporary beside it, never a half-written target. Errors name the target.
#include <functional>
#include <string>
#include <string_view>

#include "stepmap/base/result.h"

namespace stepmap {

// The temporary name write_atomically uses for `path`.
std::string temporary_path_for(const std::string& path);

// `write` writes the whole file to the path it is given; then the rename.
Status write_atomically(const std::string& path,
                        const std::function<Status(const std::string& temporary)>& write);

Status write_text_atomically(const std::string& path, std::string_view text);

}  // namespace stepmap
