// Motion Analysis TRC (core/mocap.h: parse_trc, the in-memory half of read_trc).
#include <cstddef>
#include <cstdint>

#include "stepmap/core/mocap.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stepmap::fuzz::consume(stepmap::parse_trc(stepmap::fuzz::as_text(data, size), "fuzz.trc"));
  return 0;
}
