// stepmap: online environment reconstruction and footstep planning for biped robots.
// The app and its dispatch; each group of commands registers its options in apps/cli_*.cpp.
// Diagnostics (errors, warnings, progress) go to standard error, results to standard output and
// files; the exit code follows apps/exit_codes.h.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "stepmap/apps/cli.h"
#include "stepmap/apps/exit_codes.h"
#include "stepmap/version.h"

int main(int argc, char** argv) {
  using namespace stepmap::apps;
  spdlog::set_default_logger(spdlog::stderr_color_mt("stepmap"));
  spdlog::set_pattern("stepmap: %^%l%$: %v");

  CLI::App app{"stepmap: online floor mapping and footstep planning for biped robots", "stepmap"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("stepmap ") + stepmap::kVersion);
  Commands commands;
  add_demo_commands(app, commands);
  add_plan_commands(app, commands);
  add_calibrate_commands(app, commands);
  add_sim_commands(app, commands);
  add_map_commands(app, commands);
  add_overhead_commands(app, commands);
  add_conformance_commands(app, commands);
  add_bench_commands(app, commands);
  LogFlags log;
  add_log_flags(app, log);

  // CLI11's own errors are usage errors (2) with a message that names the bad word; --help and
  // --version print on standard output and exit 0.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {
      (void)app.exit(e, std::cout, std::cerr);
      return kExitOk;
    }
    std::fprintf(stderr, "%s\nRun with --help for more information.\n",
                 describe_parse_error(app, e).c_str());
    return kExitUsage;
  }
  if (log.quiet && log.verbose) {
    std::fprintf(stderr, "stepmap: --quiet and --verbose exclude each other\n");
    return kExitUsage;
  }
  spdlog::set_level(log.quiet     ? spdlog::level::warn
                    : log.verbose ? spdlog::level::debug
                                  : spdlog::level::info);
  try {
    return commands.run_parsed();
  } catch (const std::exception& e) {
    // A reader or stage that threw instead of returning its error: still a message and an exit
    // code, not an abort.
    spdlog::error("unexpected failure: {}", e.what());
    return kExitEnvironment;
  }
}
