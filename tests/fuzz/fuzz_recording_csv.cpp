// A recording's CSV files (core/recording.h): <sensor>/frames.csv and robot.csv, both read from
// the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "stepmap/core/recording.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stepmap::fuzz::write_input("input.csv", data, size);
  stepmap::fuzz::consume(stepmap::read_frames_csv(path));
  stepmap::fuzz::consume(stepmap::read_robot_csv(path));
  return 0;
}
