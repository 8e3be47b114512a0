// A recording's YAML files (core/recording.h, core/mocap_body.h): sensors.yaml and bodies.yaml
// (the mocap body descriptions), both read from the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "stepmap/core/mocap_body.h"
#include "stepmap/core/recording.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stepmap::fuzz::write_input("input.yaml", data, size);
  stepmap::fuzz::consume(stepmap::read_sensors(path));
  stepmap::fuzz::consume(stepmap::read_bodies(path));
  return 0;
}
