#pragma once
// Runs the stepmap binary (STEPMAP_BINARY, set by tests/CMakeLists.txt) with arguments, for the
// end-to-end tests of its commands: the exit status and everything it printed (run_stepmap), or
// the exit status with standard output and standard error apart (run_stepmap_split), so that a
// test can say where a message went.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace stepmap::test {

namespace cli_detail {

// `cmd`'s exit code (-1 when it did not exit) and its standard output.
inline std::pair<int, std::string> run_shell(const std::string& cmd) {
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string output;
  if (!pipe) return {-1, output};
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) output += buf;
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};  // the exit code
}

}  // namespace cli_detail

inline std::pair<int, std::string> run_stepmap(const std::string& args) {
  return cli_detail::run_shell(std::string(STEPMAP_BINARY) + " " + args + " 2>&1");
}

struct CliRun {
  int code = -1;    // the exit code; -1 when it did not exit
  std::string out;  // standard output
  std::string err;  // standard error
};

// Standard error goes to a scratch file under the temporary folder, read back and removed.
inline CliRun run_stepmap_split(const std::string& args) {
  std::string name = (std::filesystem::temp_directory_path() / "stepmap_stderr_XXXXXX").string();
  std::vector<char> path(name.begin(), name.end());
  path.push_back('\0');
  const int fd = mkstemp(path.data());
  if (fd < 0) return {};
  close(fd);
  name = path.data();
  CliRun run;
  std::tie(run.code, run.out) =
      cli_detail::run_shell(std::string(STEPMAP_BINARY) + " " + args + " 2>'" + name + "'");
  {
    std::ifstream in(name, std::ios::binary);
    run.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::remove(name.c_str());
  return run;
}

}  // namespace stepmap::test
