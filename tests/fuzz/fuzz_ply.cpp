// Point clouds (core/point_cloud.h: read_ply_points, binary little-endian float x, y, z).
#include <cstddef>
#include <cstdint>
#include <string>

#include "stepmap/core/point_cloud.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stepmap::fuzz::write_input("points.ply", data, size);
  stepmap::fuzz::consume(stepmap::read_ply_points(path));
  return 0;
}
