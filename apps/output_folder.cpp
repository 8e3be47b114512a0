#include "stepmap/apps/output_folder.h"

#include <unistd.h>

#include <fstream>

namespace stepmap::apps {

namespace fs = std::filesystem;

Result<OutputFolder> OutputFolder::create(const std::string& final_path) {
  if (final_path.empty()) return make_error("the output folder has no name");
  fs::path final_dir = fs::path(final_path).lexically_normal();
  if (final_dir.filename().empty()) final_dir = final_dir.parent_path();  // a trailing slash
  std::error_code ec;
  if (fs::exists(final_dir, ec) && !fs::is_directory(final_dir, ec))
    return make_error(final_path + ": exists and is not a folder");
  const fs::path parent = final_dir.has_parent_path() ? final_dir.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) return make_error(final_path + ": cannot write the output folder: " + ec.message());
  const fs::path temporary =
      parent / (final_dir.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(temporary, ec);
  fs::create_directory(temporary, ec);
  if (ec) return make_error(final_path + ": cannot write the output folder: " + ec.message());
  OutputFolder folder(final_dir, temporary);
  if (!std::ofstream(temporary / ".write-test"))
    return make_error(final_path + ": the output folder cannot be written");
  fs::remove(temporary / ".write-test", ec);
  return folder;
}

OutputFolder::OutputFolder(OutputFolder&& other) noexcept
    : final_(std::move(other.final_)),
      temporary_(std::move(other.temporary_)),
      committed_(other.committed_) {
  other.committed_ = true;  // the moved-from folder removes nothing
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temporary_, ec);
}

Status OutputFolder::commit() {
  if (committed_) return ok_status();
  std::error_code ec;
  // An earlier run's folder steps aside first, so that the rename is of a whole folder onto a
  // free name; it is removed once the new one is in place.
  fs::path old;
  if (fs::exists(final_, ec)) {
    old = final_;
    old += ".old-" + std::to_string(::getpid());
    fs::remove_all(old, ec);
    fs::rename(final_, old, ec);
    if (ec) return make_error(final_.string() + ": cannot replace it: " + ec.message());
  }
  fs::rename(temporary_, final_, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, final_, ec);
    return make_error(final_.string() + ": cannot move the output into place: " + ec.message());
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
  return ok_status();
}

}  // namespace stepmap::apps
