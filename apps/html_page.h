#pragma once
// An output folder's page for people: report.html of `demo`, index.html of `map depth`,
// `map camera` and `run overhead`. One HTML file with its style inline, that refers only to files
// in its own folder by relative name, so it opens straight from the folder (file://) with no
// server and no network. A script records what a browser made of it on <body>: data-video-
// duration (seconds, once the video's metadata loaded), data-video-error (the MediaError code)
// and data-page-errors (the count of script errors); the browser test reads them.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "stepmap/base/result.h"

namespace stepmap::apps {

struct HtmlPage {
  std::string title;
  std::string summary;                                       // a paragraph under the title
  std::vector<std::pair<std::string, std::string>> figures;  // (what, value) rows
  std::string video;                                         // a file of the folder; empty: none
  std::uint32_t video_frames = 0;
  double video_fps = 4;
  std::vector<std::pair<std::string, std::string>> images;  // (file, caption), in order
  std::vector<std::string> notes;  // paragraphs after the figures: what is missing, and why
};

// A report's top-level figures as rows: numbers, strings and booleans as they read, nested
// objects and arrays (logs) left out.
std::vector<std::pair<std::string, std::string>> json_rows(const nlohmann::json& report);

// The files of `folder` whose names start with `prefix` and end in ".png", in name order.
std::vector<std::string> pictures_in(const std::string& folder, const std::string& prefix);

// The page's text; every string from `page` is escaped.
std::string render_html(const HtmlPage& page);

// Written whole (core/atomic_file.h).
Status write_html(const std::string& path, const HtmlPage& page);

}  // namespace stepmap::apps
