#pragma once
// The conformance suite: every compute shader, by name, against its scalar oracle (reference/)
// on cases drawn from a seed, with the tolerance each kernel states. One entry per shader in
// shaders/*.comp; `stepmap conformance` and the ctest conformance tests run these same cases.
//
// A case is judged by measures: each a figure of the kernel's output against the reference's
// and the most it may be (value <= limit passes). A case passes when every measure does; its
// worst measure is the one closest to (or furthest past) its limit.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "stepmap/base/result.h"
#include "stepmap/conformance/case_file.h"

namespace stepmap::vk {
class Context;
}

namespace stepmap::conformance {

struct Measure {
  std::string name;  // what is measured, e.g. "colour |kernel - reference| per channel"
  double value = 0;
  double limit = 0;
  bool pass() const { return value <= limit; }
  // value / limit; a limit of 0 gives 0 when the value is 0 and infinity otherwise.
  double ratio() const;
};

struct CaseResult {
  std::string kernel;
  std::uint64_t seed = 0;
  std::string origin;       // "generated", or the recorded case's name
  std::string description;  // the case's size and parameters, for the log
  std::vector<Measure> measures;
  std::string error;                  // the case could not run (a kernel refused it): a failure
  std::vector<std::string> features;  // device features this case used
  // Inputs, parameters, expected and actual outputs: filled when the runner was asked to keep.
  std::optional<CaseFile> file;

  bool pass() const;
  const Measure* worst() const;  // null when there are no measures
};

// A case that could not run (a refused parameter, a kernel that would not build): a failure
// with `error` and no measures.
CaseResult refused_case(std::string kernel, std::uint64_t seed, std::string error);

struct RunOptions {
  bool keep = false;  // fill CaseResult::file
  // Draw only the portable scatter path: set when the portable pipelines run replaced SPIR-V, so
  // that no case passes on a built-in native-float variant instead.
  bool portable_only = false;
};

// One kernel's entry: its shader's name, what its cases are and how to run one.
struct KernelEntry {
  std::string_view name;       // = shaders/<name>.comp
  std::string_view summary;    // what a case exercises
  std::string_view tolerance;  // the stated tolerance, in words
  CaseResult (*generated)(vk::Context& ctx, std::uint64_t seed, const RunOptions& options);
  CaseResult (*replay)(vk::Context& ctx, const CaseFile& file, const RunOptions& options);
};

std::span<const KernelEntry> kernel_entries();
const KernelEntry* find_kernel(std::string_view name);

// What a kernel's cases gave: how many ran and failed, the worst case (a failing one before any
// passing one; among them the largest ratio of measure to limit), and every failing case (with
// its file when RunOptions::keep).
struct KernelSummary {
  std::string kernel;
  std::uint32_t cases = 0, failed = 0;
  std::uint32_t recorded = 0;  // of the cases, those read from files rather than generated
  CaseResult worst;
  std::vector<CaseResult> failures;
  std::vector<std::string> features;  // every feature a case used, once
  bool pass() const { return cases > 0 && failed == 0; }
};

// Counts `r` into `s`.
void add_case(KernelSummary& s, CaseResult r);

// Whether case `a` is worse than case `b`.
bool worse(const CaseResult& a, const CaseResult& b);

// Runs `cases` generated cases of `entry`, case i with case_seed(seed, entry.name, i).
KernelSummary run_cases(vk::Context& ctx, const KernelEntry& entry, std::uint32_t cases,
                        std::uint64_t seed, const RunOptions& options);

// The seed of case `index` of a run started from `seed`: SplitMix64 of both, so that every case
// of every kernel has a seed of its own that replays it alone.
std::uint64_t case_seed(std::uint64_t seed, std::string_view kernel, std::uint32_t index);

}  // namespace stepmap::conformance
