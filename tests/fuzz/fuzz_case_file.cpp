// Conformance case files (conformance/case_file.h), as `stepmap conformance --replay` reads them.
#include <cstddef>
#include <cstdint>
#include <string>

#include "stepmap/conformance/case_file.h"
#include "stepmap/tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stepmap::fuzz::write_input("input.case", data, size);
  stepmap::fuzz::consume(stepmap::conformance::read_case_file(path));
  return 0;
}
