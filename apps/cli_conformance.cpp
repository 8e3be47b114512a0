// `stepmap conformance`: its options.
#include <memory>

#include "stepmap/apps/cli.h"
#include "stepmap/apps/conformance.h"

namespace stepmap::apps {

void add_conformance_commands(CLI::App& app, Commands& commands) {
  auto o = std::make_shared<ConformanceOptions>();
  auto* cmd = app.add_subcommand(
      "conformance",
      "Every compute shader against its scalar reference on generated cases, on this device: a "
      "line per kernel, exit 0 only when all pass");
  cmd->add_option("--device", o->device,
                  "Vulkan device: index or name substring (or STEPMAP_DEVICE)");
  auto* kernel =
      cmd->add_option("--kernel", o->kernels, "Only this kernel (repeatable; see --list)");
  auto* cases = cmd->add_option("--cases", o->cases, "Generated cases per kernel")
                    ->capture_default_str()
                    ->check(whole_number(1));
  auto* seed = cmd->add_option("--seed", o->seed, "Seed the cases are drawn from")
                   ->capture_default_str()
                   ->check(whole_number());
  cmd->add_flag("--validate", o->validate,
                "Run with the Khronos validation layer; any message it gives fails the run");
  auto* json = cmd->add_option("--json", o->json, "Write the report as JSON to this file");
  auto* keep = cmd->add_option("--keep-failures", o->keep_failures,
                               "Write each failing case to this folder as a self-contained file");
  cmd->add_option("--spirv", o->spirv,
                  "NAME=FILE: run shader NAME from this SPIR-V file instead of the built-in one "
                  "(a modified shader under test; repeatable)");
  auto* no_recorded =
      cmd->add_flag("!--no-recorded", o->recorded,
                    "Only generated cases, not the recorded ones (frames of simulator recordings)");
  auto* recorded = cmd->add_option(
      "--recorded", o->recorded_dir,
      "Folder of recorded cases (default: the installed share/stepmap/conformance)");
  // A replay runs one case and prints its every measure: the suite's options do not apply.
  cmd->add_option("--replay", o->replay, "Run one kept case file again (instead of the suite)")
      ->excludes(kernel)
      ->excludes(cases)
      ->excludes(seed)
      ->excludes(json)
      ->excludes(keep)
      ->excludes(no_recorded)
      ->excludes(recorded);
  cmd->add_flag("--list", o->list, "List the kernels, what their cases exercise and tolerances");
  commands.add(cmd, [o] { return run_conformance(*o); });
}

}  // namespace stepmap::apps
