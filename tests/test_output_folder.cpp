// A command's output folder (apps/output_folder.h): nothing of a run that does not commit stays
// behind, a committed run replaces an earlier folder whole, and what cannot be written is refused
// before any work.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "stepmap/apps/output_folder.h"
#include "temp_dir.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(OutputFolder, LeavesNothingUnlessCommitted) {
  test::TempDir tmp("output_folder");
  const fs::path final_path = tmp.path / "run";
  {
    auto folder = apps::OutputFolder::create(final_path.string());
    ASSERT_TRUE(folder.ok()) << folder.message();
    std::ofstream(folder->file("half.json")) << "{";
    EXPECT_FALSE(fs::exists(final_path));  // nothing under the final name while it runs
  }
  EXPECT_FALSE(fs::exists(final_path));
  EXPECT_EQ(entries(tmp.path), 0u);  // and no temporary folder left
}

TEST(OutputFolder, CommitReplacesAnEarlierRunWhole) {
  test::TempDir tmp("output_folder");
  const fs::path final_path = tmp.path / "run";
  fs::create_directories(final_path);
  std::ofstream(final_path / "stale.png") << "old";
  auto folder = apps::OutputFolder::create(final_path.string());
  ASSERT_TRUE(folder.ok());
  std::ofstream(folder->file("report.md")) << "new";
  EXPECT_TRUE(fs::exists(final_path / "stale.png"));  // the earlier run stays until the commit
  ASSERT_TRUE(folder->commit().ok());
  EXPECT_TRUE(fs::exists(final_path / "report.md"));
  EXPECT_FALSE(fs::exists(final_path / "stale.png"));
  EXPECT_EQ(entries(tmp.path), 1u);
}

TEST(OutputFolder, RefusesWhatCannotBeAFolder) {
  test::TempDir tmp("output_folder");
  std::ofstream(tmp.path / "a_file") << "x";
  auto on_file = apps::OutputFolder::create((tmp.path / "a_file").string());
  ASSERT_FALSE(on_file.ok());
  EXPECT_NE(on_file.message().find("a_file"), std::string::npos) << on_file.message();
  auto under_file = apps::OutputFolder::create((tmp.path / "a_file" / "run").string());
  ASSERT_FALSE(under_file.ok());
  EXPECT_NE(under_file.message().find("cannot write"), std::string::npos);
  EXPECT_FALSE(apps::OutputFolder::create("").ok());
}

}  // namespace
}  // namespace stepmap
