#pragma once
// Charts drawn by a Python script with matplotlib, for the commands that write PNG charts
// (`bench report`, `demo`, `run overhead`): a python3 that imports matplotlib, the script
// installed under share/stepmap (apps/share_files.h), and the script run on series JSON files.
// Each missing piece is an error that says what to install: the Debian package
// python3-matplotlib, or where the script was looked for.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap::apps {

struct ProgramRun {
  int code = -1;       // the exit status; 127 when it could not be started, -1 when killed
  std::string output;  // standard output and standard error, interleaved (the first MiB)
};

// Runs `args` (args[0] looked up on PATH), standard input from /dev/null, and waits for it.
ProgramRun run_program(const std::vector<std::string>& args);

// The last non-empty line of a program's output (a Python traceback's is the error).
std::string last_line(const std::string& output);

// A python3 that can import `module`: Debian's own (/usr/bin/python3, where python3-matplotlib
// and python3-scipy install), else the first python3 on PATH. `why_not` says what each gave.
std::optional<std::string> python_with(const std::string& module, std::string& why_not);

// What draws the charts: a python3 with matplotlib and the script's path.
struct ChartTools {
  std::string python, script;
};

// `script_name` under share/stepmap (or apps/ of the source tree), and a python3 with
// matplotlib. The error reads after "No charts: ": the script's absence and where it was looked
// for, or "they need python3 with matplotlib (the Debian package python3-matplotlib); ...".
Result<ChartTools> find_chart_tools(const std::string& script_name);

// One chart: the series the script reads and the PNG it writes.
struct ChartJob {
  nlohmann::json series;
  std::string png;
};

// Runs the script once on all the jobs (`SCRIPT IN1.json OUT1.png [IN2.json OUT2.png ...]`):
// each series goes to a scratch file beside its PNG (removed after), each PNG is written through
// a temporary and renamed into place only when drawn (core/atomic_file.h). One message per chart
// not drawn, naming its file and what the script said; empty when all were drawn. A script that
// exits non-zero draws none of them (it may have left one half-written).
std::vector<std::string> draw_charts(const ChartTools& tools, const std::vector<ChartJob>& jobs);

}  // namespace stepmap::apps
