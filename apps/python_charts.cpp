#include "stepmap/apps/python_charts.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "stepmap/apps/share_files.h"
#include "stepmap/core/atomic_file.h"

extern char** environ;

namespace stepmap::apps {

namespace {

namespace fs = std::filesystem;

// What a program may print into the reports and the messages; the rest is drained unread.
constexpr std::size_t kMaxProgramOutput = std::size_t{1} << 20;

// Where a job's series goes while the script runs: beside the PNG, named like a temporary.
std::string series_path_for(const std::string& png) {
  return temporary_path_for(png + ".json");
}

}  // namespace

ProgramRun run_program(const std::vector<std::string>& args) {
  ProgramRun run;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    run.output = std::string("cannot make a pipe: ") + std::strerror(errno);
    return run;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int err = ::posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (err != 0) {
    ::close(fds[0]);
    run.code = 127;
    run.output = args[0] + ": " + std::strerror(err);
    return run;
  }
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    if (run.output.size() < kMaxProgramOutput) run.output.append(buf, std::size_t(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string last_line(const std::string& output) {
  std::size_t end = output.find_last_not_of(" \n\r\t");
  if (end == std::string::npos) return "no output";
  const std::size_t start = output.rfind('\n', end);
  return output.substr(start == std::string::npos ? 0 : start + 1,
                       end + 1 - (start == std::string::npos ? 0 : start + 1));
}

std::optional<std::string> python_with(const std::string& module, std::string& why_not) {
  std::vector<std::string> candidates;
  if (fs::exists("/usr/bin/python3")) candidates.push_back("/usr/bin/python3");
  candidates.push_back("python3");
  for (const std::string& python : candidates) {
    const ProgramRun r = run_program({python, "-c", "import " + module});
    if (r.code == 0) return python;
    why_not += (why_not.empty() ? "" : "; ") + python + ": " +
               (r.code == 127 ? std::string("not found") : last_line(r.output));
  }
  return std::nullopt;
}

Result<ChartTools> find_chart_tools(const std::string& script_name) {
  auto script = find_shared(script_name, "apps/" + script_name);
  if (!script) return make_error("the chart script: " + script.message());
  std::string why_not;
  const std::optional<std::string> python = python_with("matplotlib", why_not);
  if (!python)
    return make_error(
        "they need python3 with matplotlib (the Debian package python3-matplotlib); " + why_not);
  return ChartTools{*python, script->string()};
}

std::vector<std::string> draw_charts(const ChartTools& tools, const std::vector<ChartJob>& jobs) {
  const std::string script = fs::path(tools.script).filename().string();
  std::vector<std::string> failures;
  std::vector<std::string> args = {tools.python, tools.script};
  std::vector<std::size_t> started;  // the jobs whose series were written
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::string series = series_path_for(jobs[i].png);
    if (Status written = write_text_atomically(series, jobs[i].series.dump(1)); !written) {
      failures.push_back(written.message());
      continue;
    }
    args.push_back(series);
    args.push_back(temporary_path_for(jobs[i].png));
    started.push_back(i);
  }
  if (started.empty()) return failures;
  // A script that failed may have left a chart half-written: then none of its charts counts.
  const ProgramRun r = run_program(args);
  std::error_code ec;
  for (std::size_t i : started) {
    const std::string& png = jobs[i].png;
    const std::string temporary = temporary_path_for(png);
    const std::string name = fs::path(png).filename().string();
    fs::remove(series_path_for(png), ec);
    if (r.code != 0 || !fs::is_regular_file(temporary, ec)) {
      failures.push_back(
          name + ": " + script +
          (r.code != 0 ? " failed (exit " + std::to_string(r.code) + "): " + last_line(r.output)
                       : std::string(" wrote nothing")));
      fs::remove(temporary, ec);
      continue;
    }
    fs::rename(temporary, png, ec);
    if (ec) {
      failures.push_back(png + ": " + ec.message());
      fs::remove(temporary, ec);
    }
  }
  return failures;
}

}  // namespace stepmap::apps
