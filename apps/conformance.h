#pragma once
// `stepmap conformance`: every compute shader against its scalar reference on the device
// (conformance/suite.h), a line per kernel, a JSON report, failing cases kept as files and
// replayed one at a time. Exit 0 only when every kernel passes (and, with validation, the layer
// said nothing); 1 when a case fails; 2 on bad usage; 3 when the device or the layer is missing.
#include <cstdint>
#include <string>
#include <vector>

namespace stepmap::apps {

struct ConformanceOptions {
  std::string device;                // index or name substring (or STEPMAP_DEVICE)
  std::vector<std::string> kernels;  // empty: all
  std::uint32_t cases = 8;           // per kernel
  std::uint64_t seed = 1;
  bool validate = false;
  std::string json;                // report file, empty: none
  std::string keep_failures;       // folder for failing cases, empty: none
  std::string replay;              // one case file to run again
  std::vector<std::string> spirv;  // NAME=FILE: SPIR-V that replaces shader NAME's
  bool recorded = true;            // also run the recorded cases stepmap ships
  std::string recorded_dir;        // their folder; empty: share/stepmap/conformance
  bool list = false;
};

int run_conformance(const ConformanceOptions& options);

}  // namespace stepmap::apps
