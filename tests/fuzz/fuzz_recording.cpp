// A whole recording folder (core/recording.h: open_recording): sensors.yaml, bodies.yaml,
// mocap.trc, <sensor>/frames.csv and robot.csv, and how they refer to each other. The input is
// split into files as fuzz_support.h says: the bytes before the first `@@ NAME` line are
// sensors.yaml.
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "stepmap/core/recording.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder =
      stepmap::fuzz::write_input_files("recording", data, size, "sensors.yaml");
  stepmap::fuzz::consume(stepmap::open_recording(folder.string()));
  return 0;
}
