#pragma once
// Files stepmap installs under <prefix>/share/stepmap/ and finds at run time: the benchmark
// report's chart script, the recorded conformance cases. Looked for in $STEPMAP_SHARE_DIR when
// that is set (and only there), else beside the running program (<prefix>/bin/../share/stepmap),
// else in the source tree the program was built from. The error says every place it looked.
#include <filesystem>
#include <string>

#include "stepmap/base/result.h"

namespace stepmap::apps {

// `installed`: the path under share/stepmap; `in_source`: relative to the source tree's root.
Result<std::filesystem::path> find_shared(const std::string& installed,
                                          const std::string& in_source);

}  // namespace stepmap::apps
