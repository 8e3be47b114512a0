// C3D motion capture (core/mocap.h: parse_c3d, the in-memory half of read_c3d).
#include <cstddef>
#include <cstdint>
#include <span>

#include "stepmap/core/mocap.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stepmap::fuzz::consume(stepmap::parse_c3d(std::span(data, size), "fuzz.c3d"));
  return 0;
}
