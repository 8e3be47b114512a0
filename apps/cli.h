#pragma once
// The command line of `stepmap`: each group of subcommands registers its options on the app and
// the entry point that runs once it is parsed (apps/cli_*.cpp); main.cpp parses and dispatches.
// The option structs live as long as the registry (the entry points hold them).
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace stepmap::apps {

// The entry points of the parsed leaf commands: at most one runs, and gives the exit code.
class Commands {
 public:
  void add(CLI::App* command, std::function<int()> run) {
    commands_.emplace_back(command, std::move(run));
  }
  // The exit code of the parsed command's entry point; kExitUsage when none was parsed.
  int run_parsed() const;

 private:
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands_;
};

void add_demo_commands(CLI::App& app, Commands& commands);       // devices, demo, warp-demo
void add_plan_commands(CLI::App& app, Commands& commands);       // plan
void add_calibrate_commands(CLI::App& app, Commands& commands);  // calibrate *, mocap *
void add_sim_commands(CLI::App& app, Commands& commands);        // sim
void add_map_commands(CLI::App& app, Commands& commands);        // map *, segment learn
void add_overhead_commands(CLI::App& app, Commands& commands);   // localize, eval, run overhead
void add_conformance_commands(CLI::App& app, Commands& commands);  // conformance
void add_bench_commands(CLI::App& app, Commands& commands);        // bench report

// Checks for numeric options (CLI::Range lets NaN through and CLI11 wraps "-1" into an unsigned
// 64-bit value). Each failure names the value; CLI11 prefixes the option's name.
// A finite number in [lo, hi].
CLI::Validator finite_in(double lo, double hi);
// A finite number > 0 (and <= hi).
CLI::Validator finite_positive(double hi = std::numeric_limits<double>::max());
// A finite number (any sign).
CLI::Validator finite_number();
// A whole number >= min, without a sign (for unsigned options).
CLI::Validator whole_number(std::uint64_t min = 0);

// --quiet and --verbose on `app` and every subcommand below it (either place works).
struct LogFlags {
  bool quiet = false, verbose = false;
};
void add_log_flags(CLI::App& app, LogFlags& flags);

// What to tell the user about a parse error: the command as far as it parsed, and the unknown
// word or option when there is one ("stepmap: unknown command 'frobnicate'").
std::string describe_parse_error(const CLI::App& app, const CLI::ParseError& error);

}  // namespace stepmap::apps
