// Height maps (core/height_map.h: read_height_map): the YAML and the float32 TIFF its `layers:
// height` (or `image`) names. The input is split into files as fuzz_support.h says: the bytes
// before the first `@@ NAME` line are height.yaml, and the seeds name their image
// `@@ height.tiff`.
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "stepmap/core/height_map.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder =
      stepmap::fuzz::write_input_files("height", data, size, "height.yaml");
  stepmap::fuzz::consume(stepmap::read_height_map((folder / "height.yaml").string()));
  return 0;
}
