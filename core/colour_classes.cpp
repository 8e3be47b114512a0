#include "stepmap/core/colour_classes.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>

#include "stepmap/core/atomic_file.h"
#include "stepmap/core/file_checks.h"

namespace stepmap {

namespace {

Result<std::array<std::uint8_t, 2>> read_range(const YAML::Node& node, const std::string& what) {
  if (!node || !node.IsSequence() || node.size() != 2) {
    return make_error(what + " must be [lo, hi]");
  }
  const int lo = node[0].as<int>(), hi = node[1].as<int>();
  if (lo < 0 || hi > 255 || lo > hi) {
    return make_error(what + " = [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "] (need 0 <= lo <= hi <= 255)");
  }
  return std::array<std::uint8_t, 2>{static_cast<std::uint8_t>(lo), static_cast<std::uint8_t>(hi)};
}

}  // namespace

Result<std::vector<ColourClass>> read_colour_classes(const std::string& path) {
  auto text = read_text_file(path, kMaxYamlFileBytes);
  if (!text) return make_error("colour classes: " + text.message());
  // Everything that touches the document is inside the try: a scalar document or a class that is
  // not a mapping throws YAML::BadSubscript on its first subscript.
  std::vector<ColourClass> out;
  try {
    const YAML::Node root = YAML::Load(*text);
    if (!root.IsMap()) {
      return make_error("colour classes: " + path + " is not a mapping with a 'classes' list");
    }
    const YAML::Node list = root["classes"];
    if (!list || !list.IsSequence() || list.size() == 0) {
      return make_error("colour classes: " + path + " has no 'classes' list");
    }
    if (list.size() > kMaxColourClasses) {
      return make_error("colour classes: " + path + " has " + std::to_string(list.size()) +
                        " classes (at most " + std::to_string(kMaxColourClasses) + ")");
    }
    for (std::size_t k = 0; k < list.size(); ++k) {
      const YAML::Node c = list[k];
      if (!c.IsMap()) {
        return make_error("colour classes: " + path + ": class " + std::to_string(k + 1) +
                          " (line " + std::to_string(c.Mark().line + 1) + ") is not a mapping");
      }
      ColourClass cls;
      cls.name = c["name"] ? c["name"].as<std::string>() : "class" + std::to_string(k);
      const char* channels[] = {"y", "u", "v"};
      for (int ch = 0; ch < 3; ++ch) {
        auto range = read_range(c[channels[ch]], "colour classes: " + path + ": class '" +
                                                     cls.name + "' " + channels[ch]);
        if (!range) return range.error();
        cls.lo[static_cast<std::size_t>(ch)] = (*range)[0];
        cls.hi[static_cast<std::size_t>(ch)] = (*range)[1];
      }
      if (c["display"] && c["display"].IsSequence() && c["display"].size() == 3) {
        for (std::size_t ch = 0; ch < 3; ++ch) {
          cls.display[ch] =
              static_cast<std::uint8_t>(std::clamp(c["display"][ch].as<int>(), 0, 255));
        }
      }
      out.push_back(cls);
    }
  } catch (const std::exception& e) {
    return make_error("colour classes: " + path + ": " + e.what());
  }
  return out;
}

static Status write_colour_classes_direct(const std::string& path,
                                          const std::vector<ColourClass>& classes) {
  if (classes.empty() || classes.size() > kMaxColourClasses) {
    return make_error("colour classes: 1 to " + std::to_string(kMaxColourClasses) +
                      " classes can be written");
  }
  std::ofstream out(path);
  if (!out) return make_error("colour classes: cannot write " + path);
  out << "# stepmap colour classes: YUV (BT.601, as OpenCV's COLOR_RGB2YUV) boxes, inclusive\n"
      << "classes:\n";
  for (const ColourClass& c : classes) {
    out << "  - name: " << c.name << "\n";
    const char* channels[] = {"y", "u", "v"};
    for (std::size_t ch = 0; ch < 3; ++ch) {
      out << "    " << channels[ch] << ": [" << int{c.lo[ch]} << ", " << int{c.hi[ch]} << "]\n";
    }
    out << "    display: [" << int{c.display[0]} << ", " << int{c.display[1]} << ", "
        << int{c.display[2]} << "]\n";
  }
  if (!out) return make_error("colour classes: write to " + path + " failed");
  return ok_status();
}

Status write_colour_classes(const std::string& path, const std::vector<ColourClass>& classes) {
  return write_atomically(path, [&](const std::string& temporary) {
    return write_colour_classes_direct(temporary, classes);
  });
}

Result<ColourClass> learn_colour_class(const std::string& name,
                                       std::span<const std::array<std::uint8_t, 3>> rgb_samples,
                                       const LearnOptions& options) {
  if (rgb_samples.size() < 20) {
    return make_error("learn '" + name + "': " + std::to_string(rgb_samples.size()) +
                      " sample pixels (at least 20)");
  }
  if (!(options.trim >= 0 && options.trim < 0.5) || options.margin < 0) {
    return make_error("learn '" + name + "': trim must lie in [0, 0.5) and margin be >= 0");
  }
  std::array<std::vector<std::uint8_t>, 3> channel;
  long sum[3] = {0, 0, 0};
  for (const auto& p : rgb_samples) {
    const Yuv q = rgb_to_yuv(p[0], p[1], p[2]);
    channel[0].push_back(q.y);
    channel[1].push_back(q.u);
    channel[2].push_back(q.v);
    for (int c = 0; c < 3; ++c) sum[c] += p[static_cast<std::size_t>(c)];
  }
  ColourClass cls;
  cls.name = name;
  const auto n = rgb_samples.size();
  const auto drop = static_cast<std::size_t>(options.trim * static_cast<double>(n));
  for (std::size_t c = 0; c < 3; ++c) {
    std::sort(channel[c].begin(), channel[c].end());
    cls.lo[c] = static_cast<std::uint8_t>(std::max(0, channel[c][drop] - options.margin));
    cls.hi[c] = static_cast<std::uint8_t>(std::min(255, channel[c][n - 1 - drop] + options.margin));
    cls.display[c] = static_cast<std::uint8_t>(sum[c] / static_cast<long>(n));
  }
  return cls;
}

}  // namespace stepmap
