// TUM RGB-D text files (core/recording.h): a trajectory (groundtruth.txt) and an image list
// (rgb.txt, depth.txt), both read from the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "stepmap/core/recording.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stepmap::fuzz::write_input("input.txt", data, size);
  stepmap::fuzz::consume(stepmap::read_tum_trajectory(path));
  stepmap::fuzz::consume(stepmap::read_tum_list(path));
  return 0;
}
