// Robot descriptions (core/robot_model.h: load_robot of a YAML file; the file always exists, so
// the preset names are not what is fuzzed).
#include <cstddef>
#include <cstdint>
#include <string>

#include "stepmap/core/robot_model.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stepmap::fuzz::write_input("robot.yaml", data, size);
  stepmap::fuzz::consume(stepmap::load_robot(path));
  return 0;
}
