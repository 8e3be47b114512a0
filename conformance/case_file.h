#pragma once
// A conformance case as a self-contained file: the kernel, the seed it was drawn with, its
// parameters (named lists of numbers) and its arrays (named byte blobs: inputs, the reference's
// expected output and the kernel's actual output). `stepmap conformance --keep-failures DIR`
// writes one per failing case, and `--replay FILE` runs the kernel on its inputs again.
//
// The file is a text header, then the blobs' bytes in header order (docs/FORMATS.md,
// "Conformance cases"):
//   stepmap-conformance-case 1
//   kernel <name>
//   seed <decimal>
//   number <name> <count> <value>...      (values as %.17g: doubles round-trip exactly)
//   blob <name> <bytes>
//   data
// Reading checks every count against the file's own size before allocating, so a hostile file
// costs at most its size in memory.
#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap::conformance {

struct CaseFile {
  std::string kernel;
  std::uint64_t seed = 0;
  std::map<std::string, std::vector<double>> numbers;
  std::map<std::string, std::vector<std::uint8_t>> blobs;

  template <class T>
  void put(const std::string& name, std::span<const T> values) {
    static_assert(std::is_trivially_copyable_v<T>);
    auto& bytes = blobs[name];
    bytes.resize(values.size_bytes());
    if (!values.empty()) std::memcpy(bytes.data(), values.data(), values.size_bytes());
  }
  template <class T>
  void put(const std::string& name, const std::vector<T>& values) {
    put(name, std::span<const T>(values));
  }

  // The blob `name` as an array of T; an error names the blob when it is missing or its size is
  // not a whole number of T.
  template <class T>
  Result<std::vector<T>> get(const std::string& name) const {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto it = blobs.find(name);
    if (it == blobs.end()) return make_error("the case has no array '" + name + "'");
    if (it->second.size() % sizeof(T) != 0)
      return make_error("array '" + name + "' is not a whole number of elements");
    std::vector<T> out(it->second.size() / sizeof(T));
    if (!out.empty()) std::memcpy(out.data(), it->second.data(), it->second.size());
    return out;
  }

  // The parameter `name`, which must hold exactly `count` numbers (0: any count).
  Result<std::vector<double>> number_list(const std::string& name, std::size_t count = 0) const;
  Result<double> number(const std::string& name) const;
};

// Writes `c` to `path` whole or not at all (core/atomic_file.h).
Status write_case_file(const std::string& path, const CaseFile& c);
Result<CaseFile> read_case_file(const std::string& path);
// The same from and to bytes (for tests and fuzzing).
std::string encode_case_file(const CaseFile& c);
Result<CaseFile> decode_case_file(std::string_view bytes);

}  // namespace stepmap::conformance
