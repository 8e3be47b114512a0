#pragma once
// Real files in the repository's tests/data (its README.md and each folder's PROVENANCE.md say
// where they come from). They are part of every clone, so a missing one is a failure, never a skip.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace stepmap::test {

inline std::filesystem::path test_data_path(const std::string& relative) {
  return std::filesystem::path(STEPMAP_TEST_DATA) / relative;
}

}  // namespace stepmap::test

// Declares `var` as the path and fails the test when the file is not there.
#define STEPMAP_REQUIRE_TEST_FILE(var, relative)                               \
  const std::filesystem::path var = ::stepmap::test::test_data_path(relative); \
  if (!std::filesystem::exists(var)) FAIL() << "test data missing: " << var;
