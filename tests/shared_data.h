#pragma once
// Real files from ../shared/data (DESIGN.md, "Data in this folder"): a test that needs one skips
// visibly when the folder is absent, and fails when CI is set (CI always has it).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace stepmap::test {

inline std::filesystem::path shared_data_path(const std::string& relative) {
  return std::filesystem::path(STEPMAP_SHARED_DATA) / relative;
}

}  // namespace stepmap::test

// Declares `var` as the path and returns from the test (skip, or fail in CI) when it is missing.
#define STEPMAP_REQUIRE_SHARED_FILE(var, relative)                                            \
  const std::filesystem::path var = ::stepmap::test::shared_data_path(relative);              \
  if (!std::filesystem::exists(var)) {                                                        \
    if (std::getenv("CI")) FAIL() << "shared data missing in CI: " << var;                    \
    GTEST_SKIP() << "SKIPPED: " << var << " not found (shared data lives at ../shared/data)"; \
  }
