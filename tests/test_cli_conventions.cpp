// The command line's conventions (README.md, "Exit codes"), end to end on the binary: CLI11's own
// errors are usage errors (2) naming the bad word or option, numbers are checked for range and
// finiteness, --help and --version print on standard output and exit 0, and diagnostics go to
// standard error while results stay on standard output. None of these needs a Vulkan device.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "cli.h"

namespace stepmap {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::run_stepmap_split;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(CliConventions, AnUnknownCommandIsAUsageErrorThatNamesIt) {
  const CliRun run = run_stepmap_split("frobnicate");
  EXPECT_EQ(run.code, 2) << run.err;
  EXPECT_TRUE(has(run.err, "unknown command 'frobnicate'")) << run.err;
  EXPECT_EQ(run.out, "");
  // A group's unknown command names the group and the word.
  const CliRun sub = run_stepmap_split("calibrate frobnicate");
  EXPECT_EQ(sub.code, 2) << sub.err;
  EXPECT_TRUE(has(sub.err, "stepmap calibrate: unknown command 'frobnicate'")) << sub.err;
  // No command at all: the ones there are.
  const CliRun none = run_stepmap_split("map");
  EXPECT_EQ(none.code, 2) << none.err;
  EXPECT_TRUE(has(none.err, "depth")) << none.err;
  EXPECT_TRUE(has(none.err, "camera")) << none.err;
}

TEST(CliConventions, ABadOptionIsAUsageErrorThatNamesIt) {
  // An unknown option wins over the required ones it leaves out.
  const CliRun unknown = run_stepmap_split("plan --frobnicate --start 0,0,0");
  EXPECT_EQ(unknown.code, 2) << unknown.err;
  EXPECT_TRUE(has(unknown.err, "stepmap plan: unknown option '--frobnicate'")) << unknown.err;
  EXPECT_EQ(unknown.out, "");
  const CliRun missing = run_stepmap_split("plan --start 0,0,0");
  EXPECT_EQ(missing.code, 2) << missing.err;
  EXPECT_TRUE(has(missing.err, "--goal")) << missing.err;
  const CliRun no_value = run_stepmap_split("mocap info");
  EXPECT_EQ(no_value.code, 2) << no_value.err;
  EXPECT_TRUE(has(no_value.err, "file")) << no_value.err;
  const CliRun not_a_number = run_stepmap_split("demo --steps many");
  EXPECT_EQ(not_a_number.code, 2) << not_a_number.err;
  EXPECT_TRUE(has(not_a_number.err, "--steps")) << not_a_number.err;
}

TEST(CliConventions, NumbersAreCheckedForRangeAndFiniteness) {
  const fs::path out = fs::temp_directory_path() / ("stepmap-cli-conv-" + std::to_string(getpid()));
  const std::string plan = "plan --map nowhere.yaml --start 0,0,0 --goal 1,0,0 ";
  struct Case {
    std::string args, option;
  };
  for (const Case& c : {
           Case{plan + "--deadline-ms nan", "--deadline-ms"},
           Case{plan + "--deadline-ms -5", "--deadline-ms"},
           Case{plan + "--deadline-ms inf", "--deadline-ms"},
           Case{plan + "--epsilon nan", "--epsilon"},
           Case{"sim --seed -1 --out " + out.string(), "--seed"},
           Case{"sim --duration 1e300 --out " + out.string(), "--duration"},
           Case{"demo --epsilon 0.5 --out " + out.string(), "--epsilon"},
           Case{"map depth --recording nowhere --median 7", "--median"},
           Case{"map depth --recording nowhere --far nan", "--far"},
           Case{"map camera --recording nowhere --time-offset-range -1", "--time-offset-range"},
           Case{"eval overhead --trials 0", "--trials"},
           Case{"run overhead --seed -3 --out " + out.string(), "--seed"},
       }) {
    SCOPED_TRACE(c.args);
    const CliRun run = run_stepmap_split(c.args);
    EXPECT_EQ(run.code, 2) << run.err;
    EXPECT_TRUE(has(run.err, c.option)) << run.err;
    EXPECT_EQ(run.out, "");
  }
  EXPECT_FALSE(fs::exists(out)) << "refused before any work";
}

TEST(CliConventions, HelpAndVersionGoToStandardOutputAndExitZero) {
  const CliRun help = run_stepmap_split("--help");
  EXPECT_EQ(help.code, 0) << help.err;
  EXPECT_TRUE(has(help.out, "plan")) << help.out;
  EXPECT_TRUE(has(help.out, "--quiet")) << help.out;
  EXPECT_EQ(help.err, "");
  const CliRun plan_help = run_stepmap_split("plan --help");
  EXPECT_EQ(plan_help.code, 0) << plan_help.err;
  EXPECT_TRUE(has(plan_help.out, "--deadline-ms")) << plan_help.out;
  EXPECT_EQ(plan_help.err, "");
  const CliRun version = run_stepmap_split("--version");
  EXPECT_EQ(version.code, 0) << version.err;
  EXPECT_TRUE(has(version.out, "stepmap")) << version.out;
}

TEST(CliConventions, ErrorsGoToStandardErrorNotToStandardOutput) {
  for (const std::string& args : {std::string("mocap info /nonexistent.trc"),
                                  std::string("--quiet mocap info /nonexistent.trc"),
                                  std::string("mocap info /nonexistent.trc --verbose")}) {
    SCOPED_TRACE(args);
    const CliRun run = run_stepmap_split(args);
    EXPECT_EQ(run.code, 2) << run.err;
    EXPECT_TRUE(has(run.err, "/nonexistent.trc")) << run.err;
    EXPECT_TRUE(has(run.err, "error")) << run.err;
    EXPECT_EQ(run.out, "");
  }
  const CliRun both = run_stepmap_split("--quiet --verbose devices");
  EXPECT_EQ(both.code, 2) << both.err;
  EXPECT_TRUE(has(both.err, "--quiet")) << both.err;
}

}  // namespace
}  // namespace stepmap
