#include "stepmap/apps/share_files.h"

#include <cstdlib>
#include <system_error>
#include <vector>

namespace stepmap::apps {

namespace fs = std::filesystem;

Result<fs::path> find_shared(const std::string& installed, const std::string& in_source) {
  if (const char* dir = std::getenv("STEPMAP_SHARE_DIR"); dir && *dir) {
    const fs::path p = fs::path(dir) / installed;
    std::error_code ec;
    if (fs::exists(p, ec)) return p;
    return make_error(p.string() + " is missing (STEPMAP_SHARE_DIR names the folder that holds " +
                      installed + ")");
  }
  std::vector<fs::path> tried;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    tried.push_back(
        (exe.parent_path() / ".." / "share" / "stepmap" / installed).lexically_normal());
#ifdef STEPMAP_SOURCE_DIR
  tried.push_back(fs::path(STEPMAP_SOURCE_DIR) / in_source);
#endif
  std::string where;
  for (const fs::path& p : tried) {
    if (fs::exists(p, ec)) return p;
    where += (where.empty() ? "" : ", ") + p.string();
  }
  return make_error(installed + " is missing (looked for " + where +
                    "; set STEPMAP_SHARE_DIR to the folder that holds it)");
}

}  // namespace stepmap::apps
