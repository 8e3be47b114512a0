#pragma once
// Runs the stepmap binary (STEPMAP_BINARY, set by tests/CMakeLists.txt) with arguments, for the
// end-to-end tests of its commands: the exit status and everything it printed.
#include <sys/wait.h>

#include <cstdio>
#include <string>
#include <utility>

namespace stepmap::test {

inline std::pair<int, std::string> run_stepmap(const std::string& args) {
  const std::string cmd = std::string(STEPMAP_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string output;
  if (!pipe) return {-1, output};
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) output += buf;
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};  // the exit code
}

}  // namespace stepmap::test
