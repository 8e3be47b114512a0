#pragma once
// The one exit-code rule of every stepmap command (README.md, "Exit codes"). Each command's entry
// point returns one of these; main() turns CLI11's own errors into kExitUsage.

namespace stepmap::apps {

// Done.
inline constexpr int kExitOk = 0;
// Ran, but its goal or a check was not met: a demo or run that did not reach the goal or
// collided, no plan found, a calibration or estimate that failed on valid input. Its report, if
// it writes one, is the answer.
inline constexpr int kExitNotMet = 1;
// Usage or bad input: an unknown command or option, a bad or out-of-range value, an unreadable
// or invalid input file, an unwritable output path found before the work starts.
inline constexpr int kExitUsage = 2;
// The environment failed: no Vulkan device, a device failure, an I/O error mid-run.
inline constexpr int kExitEnvironment = 3;

}  // namespace stepmap::apps
