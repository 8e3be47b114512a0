#include "stepmap/core/map_picture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "stepmap/core/image_io.h"

namespace stepmap {

namespace {

// BGR, as OpenCV draws.
const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kPaper(255, 255, 255);
const cv::Vec3b kUnknownHeight(210, 200, 200);  // light grey-blue: no viridis shade is grey
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.45;

// Where the grid lands in the picture: cells of `scale` px, margins for ticks and the legend.
struct Frame {
  GridSpec grid;
  int scale = 1;
  int left = 64, top = 30, right = 150, bottom = 48;
  int map_w() const { return static_cast<int>(grid.width) * scale; }
  int map_h() const { return static_cast<int>(grid.height) * scale; }
  // World metres to picture pixels (y up).
  cv::Point2d px(double x, double y) const {
    return {left + (x - grid.x0) / grid.resolution * scale,
            top + map_h() - (y - grid.y0) / grid.resolution * scale};
  }
};

Frame frame_for(const GridSpec& grid) {
  Frame f;
  f.grid = grid;
  const std::uint32_t side = std::max<std::uint32_t>(1, std::max(grid.width, grid.height));
  f.scale = std::max(1, static_cast<int>((kMinPictureSide + side - 1) / side));
  return f;
}

// A round tick spacing giving 3 to 8 ticks over `extent` metres.
double tick_step(double extent) {
  for (double step : {0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0}) {
    if (extent / step <= 8) return step;
  }
  return 100.0;
}

std::string metres(double v, double step) {
  char text[32];
  std::snprintf(text, sizeof text, step < 0.1 ? "%.2f" : (step < 1 ? "%.1f" : "%.0f"), v);
  return text;
}

void label(cv::Mat& img, const std::string& text, cv::Point at, double scale = kTextScale) {
  cv::putText(img, text, at, kFont, scale, kInk, 1, cv::LINE_AA);
}

int text_width(const std::string& text) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, kTextScale, 1, &baseline).width;
}

// The axes' metre ticks, their labels and a scale bar in the map's lower left corner.
void draw_axes(cv::Mat& img, const Frame& f) {
  const GridSpec& g = f.grid;
  const double step = tick_step(std::max(g.width_m(), g.height_m()));
  const cv::Rect box(f.left, f.top, f.map_w(), f.map_h());
  cv::rectangle(img, box, kInk, 1);
  for (double x = std::ceil(g.x0 / step) * step; x <= g.x0 + g.width_m() + 1e-9; x += step) {
    const int u = static_cast<int>(std::lround(f.px(x, g.y0).x));
    cv::line(img, {u, box.br().y}, {u, box.br().y + 5}, kInk, 1);
    const std::string t = metres(x, step);
    label(img, t, {u - text_width(t) / 2, box.br().y + 20});
  }
  for (double y = std::ceil(g.y0 / step) * step; y <= g.y0 + g.height_m() + 1e-9; y += step) {
    const int v = static_cast<int>(std::lround(f.px(g.x0, y).y));
    cv::line(img, {box.x - 5, v}, {box.x, v}, kInk, 1);
    const std::string t = metres(y, step);
    label(img, t, {box.x - 9 - text_width(t), v + 5});
  }
  label(img, "x [m]", {box.x + box.width / 2 - 16, box.br().y + 40});
  label(img, "y [m]", {f.left - 44, f.top - 12});
  // The scale bar: one tick step, white on a dark backing so it shows on any colour.
  const cv::Point a(box.x + 12, box.br().y - 14);
  const cv::Point b(a.x + static_cast<int>(std::lround(step / g.resolution * f.scale)), a.y);
  const std::string t = metres(step, step) + " m";
  cv::rectangle(img, {a.x - 4, a.y - 20}, {std::max(b.x, a.x + text_width(t)) + 4, a.y + 6},
                cv::Scalar(40, 40, 40), cv::FILLED);
  cv::line(img, a, b, kPaper, 3);
  cv::putText(img, t, {a.x, a.y - 6}, kFont, kTextScale, kPaper, 1, cv::LINE_AA);
}

void draw_outlines(cv::Mat& img, const Frame& f, const std::vector<MapOutline>& outlines) {
  for (const MapOutline& o : outlines) {
    std::vector<cv::Point> pts;
    for (const Eigen::Vector2d& c : o.corners) {
      const cv::Point2d p = f.px(c.x(), c.y());
      pts.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    }
    if (pts.size() < 2) continue;
    cv::polylines(img, pts, true, cv::Scalar(o.rgb[2], o.rgb[1], o.rgb[0]), 2, cv::LINE_AA);
  }
}

// A legend swatch and its text at row `y` of the right margin.
void swatch(cv::Mat& img, const Frame& f, int y, const cv::Vec3b& bgr, const std::string& text) {
  const int x = f.left + f.map_w() + 16;
  cv::rectangle(img, {x, y}, {x + 18, y + 14}, cv::Scalar(bgr[0], bgr[1], bgr[2]), cv::FILLED);
  cv::rectangle(img, {x, y}, {x + 18, y + 14}, kInk, 1);
  label(img, text, {x + 26, y + 12});
}

constexpr int kLegendRow = 22;  // px between legend entries

// The outlines' legend entries, each once, in order.
std::vector<const MapOutline*> legend_entries(const std::vector<MapOutline>& outlines) {
  std::vector<const MapOutline*> listed;
  for (const MapOutline& o : outlines) {
    const auto same = [&](const MapOutline* l) {
      return l->legend == o.legend;
    };
    if (!o.legend.empty() && std::none_of(listed.begin(), listed.end(), same)) listed.push_back(&o);
  }
  return listed;
}

// The outlines' legend entries from row `y` of the right margin down.
void outline_legend(cv::Mat& img, const Frame& f, int y, const std::vector<MapOutline>& outlines) {
  const std::vector<const MapOutline*> listed = legend_entries(outlines);
  const int x = f.left + f.map_w() + 16;
  for (const MapOutline* o : listed) {
    cv::rectangle(img, {x + 2, y + 2}, {x + 16, y + 12},
                  cv::Scalar(o->rgb[2], o->rgb[1], o->rgb[0]), 2, cv::LINE_AA);
    label(img, o->legend, {x + 26, y + 12});
    y += kLegendRow;
  }
}

// Taller where the legend, ending at row `legend_bottom`, would run past a short map's picture.
void fit_legend(cv::Mat& img, int legend_bottom) {
  const int rows = legend_bottom + 8;
  if (rows <= img.rows) return;
  cv::Mat grown;
  cv::copyMakeBorder(img, grown, 0, rows - img.rows, 0, 0, cv::BORDER_CONSTANT, kPaper);
  img = grown;
}

cv::Mat blank(const Frame& f) {
  return cv::Mat(f.top + f.map_h() + f.bottom, f.left + f.map_w() + f.right, CV_8UC3, kPaper);
}

// Every cell of the map as a square of `scale` px, coloured by `bgr_of(i, j)`.
template <typename BgrOf>
void paint_cells(cv::Mat& img, const Frame& f, BgrOf bgr_of) {
  for (std::uint32_t j = 0; j < f.grid.height; ++j) {
    const int v0 = f.top + f.map_h() - static_cast<int>(j + 1) * f.scale;
    for (std::uint32_t i = 0; i < f.grid.width; ++i) {
      const cv::Vec3b c = bgr_of(i, j);
      const int u0 = f.left + static_cast<int>(i) * f.scale;
      for (int dv = 0; dv < f.scale; ++dv) {
        cv::Vec3b* row = img.ptr<cv::Vec3b>(v0 + dv) + u0;
        std::fill(row, row + f.scale, c);
      }
    }
  }
}

ImageRGB8 to_rgb(const cv::Mat& bgr) {
  ImageRGB8 out(static_cast<std::uint32_t>(bgr.cols), static_cast<std::uint32_t>(bgr.rows));
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, out.pixels.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return out;
}

}  // namespace

ImageRGB8 height_picture(const HeightMap& map, float low, float high,
                         const std::vector<MapOutline>& outlines) {
  const Frame f = frame_for(map.grid);
  cv::Mat img = blank(f);
  if (!(high > low)) high = low + 1.0f;
  // The 256 viridis shades, index 0 = low.
  cv::Mat ramp(1, 256, CV_8UC1), shades;
  for (int k = 0; k < 256; ++k) ramp.at<std::uint8_t>(0, k) = static_cast<std::uint8_t>(k);
  cv::applyColorMap(ramp, shades, cv::COLORMAP_VIRIDIS);
  const auto shade = [&](float h) {
    const float s = std::clamp((h - low) / (high - low), 0.0f, 1.0f);
    return shades.at<cv::Vec3b>(0, static_cast<int>(std::lround(s * 255)));
  };
  if (map.height.size() == map.grid.cell_count()) {
    paint_cells(img, f, [&](std::uint32_t i, std::uint32_t j) {
      const float h = map.at(i, j);
      return std::isfinite(h) ? shade(h) : kUnknownHeight;
    });
  }
  draw_outlines(img, f, outlines);
  draw_axes(img, f);
  // The colour bar: high at the top, five labelled ticks, then the unknown swatch.
  const int x = f.left + f.map_w() + 16, bar_top = f.top + 24;
  // The bar leaves room under it for the unknown swatch and the outlines' legend.
  const int legend_h = kLegendRow * static_cast<int>(legend_entries(outlines).size());
  const int bar_h = std::max(120, std::min(f.map_h() - 80 - legend_h, 400));
  fit_legend(img, bar_top + bar_h + 44 + legend_h);
  label(img, "height [m]", {x, f.top + 10});
  for (int r = 0; r < bar_h; ++r) {
    const cv::Vec3b c = shade(high - (high - low) * static_cast<float>(r) / (bar_h - 1));
    cv::line(img, {x, bar_top + r}, {x + 18, bar_top + r}, cv::Scalar(c[0], c[1], c[2]), 1);
  }
  cv::rectangle(img, {x, bar_top}, {x + 18, bar_top + bar_h}, kInk, 1);
  for (int t = 0; t <= 4; ++t) {
    const double value = high - (high - low) * t / 4.0;
    const int v = bar_top + (bar_h - 1) * t / 4;
    cv::line(img, {x + 18, v}, {x + 23, v}, kInk, 1);
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", value);
    label(img, text, {x + 27, v + 5});
  }
  swatch(img, f, bar_top + bar_h + 16, kUnknownHeight, "unknown");
  outline_legend(img, f, bar_top + bar_h + 44, outlines);
  return to_rgb(img);
}

ImageRGB8 occupancy_picture(const OccupancyGrid& map, const std::vector<MapOutline>& outlines) {
  const Frame f = frame_for(map.grid);
  cv::Mat img = blank(f);
  const cv::Vec3b free_c(254, 254, 254), occupied_c(0, 0, 0), unknown_c(205, 205, 205);
  if (map.cells.size() == map.grid.cell_count()) {
    paint_cells(img, f, [&](std::uint32_t i, std::uint32_t j) {
      const std::int8_t v = map.at(i, j);
      return v < 0 ? unknown_c : (v >= 65 ? occupied_c : (v <= 19 ? free_c : unknown_c));
    });
  }
  draw_outlines(img, f, outlines);
  draw_axes(img, f);
  fit_legend(img, f.top + 100 + kLegendRow * static_cast<int>(legend_entries(outlines).size()));
  label(img, "occupancy", {f.left + f.map_w() + 16, f.top + 10});
  swatch(img, f, f.top + 24, free_c, "free");
  swatch(img, f, f.top + 46, occupied_c, "occupied");
  swatch(img, f, f.top + 68, unknown_c, "unknown");
  outline_legend(img, f, f.top + 100, outlines);
  return to_rgb(img);
}

Status write_height_png(const std::string& png_path, const HeightMap& map, float low, float high,
                        const std::vector<MapOutline>& outlines) {
  if (map.height.size() != map.grid.cell_count() || map.grid.cell_count() == 0)
    return make_error(png_path + ": height map buffer does not match its grid");
  return write_png(png_path, height_picture(map, low, high, outlines));
}

Status write_occupancy_png(const std::string& png_path, const OccupancyGrid& map,
                           const std::vector<MapOutline>& outlines) {
  if (map.cells.size() != map.grid.cell_count() || map.grid.cell_count() == 0)
    return make_error(png_path + ": occupancy grid buffer does not match its grid");
  return write_png(png_path, occupancy_picture(map, outlines));
}

}  // namespace stepmap
