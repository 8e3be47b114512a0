// map_server occupancy maps (core/occupancy_grid.h: read_occupancy_map): the YAML and the PGM or
// PNG it names. The input is split into files as fuzz_support.h says: the bytes before the first
// `@@ NAME` line are map.yaml, and the seeds name their image `@@ map.pgm` or `@@ map.png`.
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "stepmap/core/occupancy_grid.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder =
      stepmap::fuzz::write_input_files("map", data, size, "map.yaml");
  stepmap::fuzz::consume(stepmap::read_occupancy_map((folder / "map.yaml").string()));
  return 0;
}
