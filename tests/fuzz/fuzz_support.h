#pragma once
// What the libFuzzer targets share (docs/RELIABILITY.md, Fuzzing): a scratch folder of this
// process's own, for the readers that take a path, and the split of one input into the several
// files that a map (YAML + image) or a recording (a folder of files) is made of.
//
// Each target only calls its readers and lets them return, ok or an error: a crash, a sanitizer
// report, an exception that escapes, a time-out or an allocation past libFuzzer's limits is the
// finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace stepmap::fuzz {

namespace detail {

inline void remove_scratch();

inline const std::filesystem::path* make_scratch() {
  std::error_code ec;
  std::filesystem::path base = std::filesystem::temp_directory_path(ec);
  if (ec) base = "/tmp";
  // The pid makes the folder this process's own: libFuzzer's -fork and -jobs run several at once.
  const auto* dir =
      new std::filesystem::path(base / ("stepmap_fuzz_" + std::to_string(::getpid())));
  std::filesystem::remove_all(*dir, ec);
  std::filesystem::create_directories(*dir, ec);
  std::atexit(remove_scratch);
  return dir;
}

}  // namespace detail

// $TMPDIR/stepmap_fuzz_<pid>, made on first use and removed at exit (a crash leaves it behind;
// scripts/fuzz.sh points TMPDIR into build-fuzz/). Never destroyed, so the exit handler that
// removes the folder can still read its name.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path* const dir = detail::make_scratch();
  return *dir;
}

inline void detail::remove_scratch() {
  std::error_code ec;
  std::filesystem::remove_all(scratch_dir(), ec);
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Writes `bytes` to `path` (its folder made first), replacing what was there.
inline void write_bytes(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The input as the file scratch_dir()/name; returns its path.
inline std::string write_input(const std::string& name, const std::uint8_t* data,
                               std::size_t size) {
  const std::filesystem::path path = scratch_dir() / name;
  write_bytes(path, as_text(data, size));
  return path.string();
}

// One input as several files. The input is a sequence of sections: the bytes before the first
// header line go to `first_name`, and each header line `@@ NAME` (at the input's start or right
// after a newline, which then belongs to the header) starts the file NAME, up to the next header.
//
//   image: map.pgm            -> map.yaml (first_name)
//   resolution: 0.05
//   ...
//   @@ map.pgm                -> map.pgm: "P5\n2 2\n255\n...."
//   P5
//   ...
//
// A NAME is a relative path of at most 4 parts of [A-Za-z0-9._-] (no "." or ".." part), at most
// 64 characters; a section with another name is dropped, so no input writes outside its folder.
// At most 16 files; a later section of the same name replaces the earlier one.
struct InputFile {
  std::string name;
  std::string_view bytes;
};

inline bool safe_name(std::string_view name) {
  if (name.empty() || name.size() > 64 || name.front() == '/' || name.back() == '/') return false;
  int parts = 1;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= name.size(); ++i) {
    if (i < name.size() && name[i] != '/') {
      const char c = name[i];
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '-';
      if (!ok) return false;
      continue;
    }
    const std::string_view part = name.substr(start, i - start);
    if (part.empty() || part == "." || part == "..") return false;
    if (i < name.size() && ++parts > 4) return false;
    start = i + 1;
  }
  return true;
}

inline std::vector<InputFile> split_input(std::string_view input, const std::string& first_name) {
  constexpr std::string_view kHeader = "@@ ";
  constexpr std::size_t kMaxFiles = 16;
  std::vector<InputFile> files;
  auto add = [&](std::string name, std::string_view bytes) {
    if (!safe_name(name)) return;
    for (InputFile& f : files) {
      if (f.name == name) {
        f.bytes = bytes;
        return;
      }
    }
    if (files.size() < kMaxFiles) files.push_back({std::move(name), bytes});
  };
  // Where the next header at or after `from` (a line start) begins, and where the section before
  // it ends: the newline before a header is the separator's, not the section's.
  auto next_header = [&](std::size_t from, std::size_t& section_end) {
    for (std::size_t at = from; at < input.size();) {
      const std::size_t found = input.find(kHeader, at);
      if (found == std::string_view::npos) break;
      if (found == from) {  // an empty section
        section_end = from;
        return found;
      }
      if (input[found - 1] == '\n') {
        section_end = found - 1;
        return found;
      }
      at = found + 1;
    }
    section_end = input.size();
    return std::string_view::npos;
  };
  std::size_t section_end = 0;
  std::size_t header = next_header(0, section_end);
  add(first_name, input.substr(0, section_end));
  while (header != std::string_view::npos) {
    const std::size_t name_at = header + kHeader.size();
    std::size_t line_end = input.find('\n', name_at);
    if (line_end == std::string_view::npos) line_end = input.size();
    std::string_view name = input.substr(name_at, line_end - name_at);
    if (!name.empty() && name.back() == '\r') name.remove_suffix(1);
    const std::size_t body = line_end < input.size() ? line_end + 1 : input.size();
    header = next_header(body, section_end);
    add(std::string(name), input.substr(body, section_end - body));
  }
  return files;
}

// The input's files written into a fresh folder scratch_dir()/<folder> (emptied first, so no file
// of an earlier input is left); returns the folder.
inline std::filesystem::path write_input_files(const std::string& folder, const std::uint8_t* data,
                                               std::size_t size, const std::string& first_name) {
  const std::filesystem::path dir = scratch_dir() / folder;
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
  for (const InputFile& f : split_input(as_text(data, size), first_name)) {
    write_bytes(dir / f.name, f.bytes);
  }
  return dir;
}

// Keeps the optimiser from dropping a call whose result is otherwise unused: the target looks at
// whether the reader succeeded, and at its message when it did not, and nothing else.
template <class R>
void consume(const R& result) {
  volatile std::size_t sink = result.ok() ? 1 : result.message().size();
  (void)sink;
}

}  // namespace stepmap::fuzz
