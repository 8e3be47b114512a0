#pragma once
// A command's output folder, written under a temporary name beside it (`NAME.partial-PID`) and
// renamed into place only when the command has its answer: a run that is killed, or that fails
// on bad input or a broken environment (exit 2 or 3), leaves no half-written or misleading folder
// behind, and a folder of an earlier run stays as it was until the new one replaces it whole.
#include <filesystem>
#include <string>

#include "stepmap/base/result.h"

namespace stepmap::apps {

class OutputFolder {
 public:
  // Creates the temporary folder beside `final_path` (and the parents of `final_path`); an error
  // names the folder when it cannot be made or written.
  static Result<OutputFolder> create(const std::string& final_path);
  OutputFolder(OutputFolder&& other) noexcept;
  OutputFolder& operator=(OutputFolder&&) = delete;
  OutputFolder(const OutputFolder&) = delete;
  ~OutputFolder();  // not committed: the temporary folder and all in it are removed

  // Where the command writes, until commit().
  const std::filesystem::path& path() const { return temporary_; }
  std::string file(const std::string& name) const { return (temporary_ / name).string(); }
  const std::filesystem::path& final_path() const { return final_; }

  // Moves the folder into place, replacing a folder of that name (not a file).
  Status commit();

 private:
  OutputFolder(std::filesystem::path final_path, std::filesystem::path temporary)
      : final_(std::move(final_path)), temporary_(std::move(temporary)) {}
  std::filesystem::path final_, temporary_;
  bool committed_ = false;
};

}  // namespace stepmap::apps
