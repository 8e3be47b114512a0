#include "stepmap/core/atomic_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <system_error>

namespace stepmap {

namespace fs = std::filesystem;

std::string temporary_path_for(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() /
          (p.stem().string() + ".partial-" + std::to_string(::getpid()) + p.extension().string()))
      .string();
}

Status write_atomically(const std::string& path,
                        const std::function<Status(const std::string& temporary)>& write) {
  const std::string temporary = temporary_path_for(path);
  Status written = write(temporary);
  std::error_code ec;
  if (!written) {
    fs::remove(temporary, ec);
    // The writer named the file it was given; the caller knows the target.
    std::string message = written.message();
    for (std::size_t at = message.find(temporary); at != std::string::npos;
         at = message.find(temporary, at + path.size())) {
      message.replace(at, temporary.size(), path);
    }
    return make_error(message);
  }
  fs::rename(temporary, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    return make_error(path + ": cannot write: " + ec.message());
  }
  return ok_status();
}

Status write_text_atomically(const std::string& path, std::string_view text) {
  return write_atomically(path, [&](const std::string& temporary) -> Status {
    std::ofstream out(temporary, std::ios::binary);
    if (!out) return make_error(path + ": cannot write (is the folder writable?)");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out.flush()) return make_error(path + ": write failed");
    return ok_status();
  });
}

}  // namespace stepmap
