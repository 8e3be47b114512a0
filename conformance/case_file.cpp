#include "stepmap/conformance/case_file.h"

#include <charconv>
#include <cstdio>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap::conformance {

namespace {

constexpr std::string_view kMagic = "stepmap-conformance-case 1";
constexpr std::size_t kMaxHeaderBytes = std::size_t{1} << 20;
constexpr std::size_t kMaxNumbers = 1u << 16;  // per list

// A name is one word of letters, digits and ._- (it is written unquoted).
bool valid_name(std::string_view name) {
  if (name.empty() || name.size() > 128) return false;
  for (char ch : name) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '.' || ch == '-';
    if (!ok) return false;
  }
  return true;
}

std::vector<std::string_view> words_of(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && line[i] == ' ') ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

template <class T>
bool parse_whole(std::string_view word, T& out) {
  const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), out);
  return ec == std::errc() && end == word.data() + word.size();
}

bool parse_double(std::string_view word, double& out) {
  // from_chars for double is in GCC 12's libstdc++; "nan" and "inf" parse as themselves.
  return parse_whole(word, out);
}

}  // namespace

Result<std::vector<double>> CaseFile::number_list(const std::string& name,
                                                  std::size_t count) const {
  const auto it = numbers.find(name);
  if (it == numbers.end()) return make_error("the case has no parameter '" + name + "'");
  if (count != 0 && it->second.size() != count) {
    return make_error("parameter '" + name + "' holds " + std::to_string(it->second.size()) +
                      " numbers, not " + std::to_string(count));
  }
  return it->second;
}

Result<double> CaseFile::number(const std::string& name) const {
  auto list = number_list(name, 1);
  if (!list) return list.error();
  return list->front();
}

std::string encode_case_file(const CaseFile& c) {
  std::string out;
  out += kMagic;
  out += "\nkernel " + c.kernel + "\nseed " + std::to_string(c.seed) + "\n";
  char buf[40];
  for (const auto& [name, values] : c.numbers) {
    out += "number " + name + " " + std::to_string(values.size());
    for (double v : values) {
      std::snprintf(buf, sizeof buf, " %.17g", v);
      out += buf;
    }
    out += "\n";
  }
  for (const auto& [name, bytes] : c.blobs)
    out += "blob " + name + " " + std::to_string(bytes.size()) + "\n";
  out += "data\n";
  for (const auto& [name, bytes] : c.blobs) out.append(bytes.begin(), bytes.end());
  return out;
}

Result<CaseFile> decode_case_file(std::string_view bytes) {
  CaseFile c;
  std::vector<std::pair<std::string, std::size_t>> blob_sizes;
  std::size_t pos = 0;
  bool magic_seen = false, data_seen = false;
  while (!data_seen) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos || end > kMaxHeaderBytes)
      return make_error("not a conformance case: the header does not end in a 'data' line");
    const std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    if (!magic_seen) {
      if (line != kMagic)
        return make_error("not a conformance case: it does not begin '" + std::string(kMagic) +
                          "'");
      magic_seen = true;
      continue;
    }
    const auto w = words_of(line);
    if (w.empty()) continue;
    const std::string key(w[0]);
    if (key == "data" && w.size() == 1) {
      data_seen = true;
    } else if (key == "kernel" && w.size() == 2 && valid_name(w[1])) {
      c.kernel = std::string(w[1]);
    } else if (key == "seed" && w.size() == 2 && parse_whole(w[1], c.seed)) {
    } else if (key == "number" && w.size() >= 3 && valid_name(w[1])) {
      std::size_t n = 0;
      if (!parse_whole(w[2], n) || n > kMaxNumbers || w.size() != 3 + n)
        return make_error("parameter '" + std::string(w[1]) + "': the count does not match");
      std::vector<double> values(n);
      for (std::size_t i = 0; i < n; ++i) {
        if (!parse_double(w[3 + i], values[i]))
          return make_error("parameter '" + std::string(w[1]) + "': '" + std::string(w[3 + i]) +
                            "' is not a number");
      }
      c.numbers[std::string(w[1])] = std::move(values);
    } else if (key == "blob" && w.size() == 3 && valid_name(w[1])) {
      std::size_t n = 0;
      if (!parse_whole(w[2], n)) return make_error("array '" + std::string(w[1]) + "': bad size");
      blob_sizes.emplace_back(std::string(w[1]), n);
    } else {
      return make_error("conformance case: a header line is not understood: '" +
                        std::string(line.substr(0, 80)) + "'");
    }
  }
  if (c.kernel.empty()) return make_error("conformance case: no 'kernel' line");
  // The sizes must add up to what the file holds, checked before anything is allocated.
  std::size_t remaining = bytes.size() - pos;
  for (const auto& [name, n] : blob_sizes) {
    if (n > remaining)
      return make_error("array '" + name + "' claims " + std::to_string(n) +
                        " bytes; the file holds " + std::to_string(remaining) + " more");
    remaining -= n;
  }
  if (remaining != 0)
    return make_error("conformance case: " + std::to_string(remaining) +
                      " bytes follow the last array");
  for (const auto& [name, n] : blob_sizes) {
    if (c.blobs.count(name)) return make_error("array '" + name + "' appears twice");
    const auto* first = reinterpret_cast<const std::uint8_t*>(bytes.data() + pos);
    c.blobs[name].assign(first, first + n);
    pos += n;
  }
  return c;
}

Status write_case_file(const std::string& path, const CaseFile& c) {
  return write_text_atomically(path, encode_case_file(c));
}

Result<CaseFile> read_case_file(const std::string& path) {
  auto bytes = read_file_bounded(path, kMaxDataFileBytes);
  if (!bytes) return bytes.error();
  auto c = decode_case_file(*bytes);
  if (!c) return make_error(path + ": " + c.message());
  return c;
}

}  // namespace stepmap::conformance
