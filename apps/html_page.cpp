#include "stepmap/apps/html_page.h"

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "stepmap/core/atomic_file.h"

namespace stepmap::apps {

namespace {

std::string escaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

constexpr const char* kStyle = R"(
body { font-family: sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
table { border-collapse: collapse; margin: 1em 0; }
td { border-bottom: 1px solid #ddd; padding: 4px 12px; }
td:last-child { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1.5em 0; }
figure img, video { max-width: 100%; border: 1px solid #ccc; }
figcaption { color: #555; font-size: 90%; }
p.note { color: #8a4b00; }
)";

// What the browser made of the page, on <body>, for people and for the browser test.
constexpr const char* kScript = R"(
<script>
  var pageErrors = 0;
  // In the capture phase, so an image that fails to load counts too.
  window.addEventListener('error', function () {
    document.body.dataset.pageErrors = String(++pageErrors);
  }, true);
  document.body.dataset.pageErrors = '0';
  var video = document.querySelector('video');
  if (video) {
    video.addEventListener('loadedmetadata', function () {
      document.body.dataset.videoDuration = String(video.duration);
    });
    video.addEventListener('error', function () {
      document.body.dataset.videoError = String(video.error ? video.error.code : -1);
    });
  }
</script>
)";

}  // namespace

std::vector<std::pair<std::string, std::string>> json_rows(const nlohmann::json& report) {
  std::vector<std::pair<std::string, std::string>> rows;
  for (const auto& [key, value] : report.items()) {
    if (value.is_structured()) continue;
    rows.emplace_back(key, value.is_string() ? value.get<std::string>() : value.dump());
  }
  return rows;
}

std::vector<std::string> pictures_in(const std::string& folder, const std::string& prefix) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && entry.path().extension() == ".png") names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string render_html(const HtmlPage& page) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
    << escaped(page.title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n<h1>"
    << escaped(page.title) << "</h1>\n";
  if (!page.summary.empty()) h << "<p>" << escaped(page.summary) << "</p>\n";
  if (!page.video.empty()) {
    h << "<figure><video src=\"" << escaped(page.video)
      << "\" controls autoplay muted loop playsinline preload=\"auto\"></video><figcaption>"
      << page.video_frames << " frames at " << page.video_fps
      << " a second</figcaption></figure>\n";
  }
  if (!page.figures.empty()) {
    h << "<table>\n";
    for (const auto& [what, value] : page.figures)
      h << "<tr><td>" << escaped(what) << "</td><td>" << escaped(value) << "</td></tr>\n";
    h << "</table>\n";
  }
  for (const std::string& note : page.notes) h << "<p class=\"note\">" << escaped(note) << "</p>\n";
  for (const auto& [file, caption] : page.images) {
    h << "<figure><img src=\"" << escaped(file) << "\" alt=\"" << escaped(caption)
      << "\"><figcaption>" << escaped(caption) << "</figcaption></figure>\n";
  }
  h << kScript << "</body>\n</html>\n";
  return h.str();
}

Status write_html(const std::string& path, const HtmlPage& page) {
  return write_text_atomically(path, render_html(page));
}

}  // namespace stepmap::apps
