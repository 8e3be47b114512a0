// Colour classes for segmentation (core/colour_classes.h: read_colour_classes).
#include <cstddef>
#include <cstdint>
#include <string>

#include "stepmap/core/colour_classes.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stepmap::fuzz::write_input("classes.yaml", data, size);
  stepmap::fuzz::consume(stepmap::read_colour_classes(path));
  return 0;
}
