// Camera calibration files (core/calibration_file.h: read_calibration): OpenCV FileStorage, which
// also takes XML and JSON.
#include <cstddef>
#include <cstdint>
#include <string>

#include "stepmap/core/calibration_file.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stepmap::fuzz::write_input("calibration.yaml", data, size);
  stepmap::fuzz::consume(stepmap::read_calibration(path));
  return 0;
}
