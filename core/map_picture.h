#pragma once
// Pictures of maps for people; the float TIFF and the PGM stay the data. Each picture is at least
// 600 px on its long side whatever the grid's resolution (cells drawn as squares of whole
// pixels), north (+y) up, with metre ticks on both axes, a scale bar, and a legend: for heights a
// perceptual colour map (viridis) with a colour bar labelled in metres and a swatch for unknown
// cells, which get a colour no height has; for occupancy the map_server shades of free, occupied
// and unknown. Outlines (footsteps, a plan) in world metres are drawn on top.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "stepmap/base/result.h"
#include "stepmap/core/height_map.h"
#include "stepmap/core/image.h"
#include "stepmap/core/occupancy_grid.h"

namespace stepmap {

// A closed polygon in world metres, its RGB colour and its legend entry (outlines that share one
// are listed once; empty: none).
struct MapOutline {
  std::vector<Eigen::Vector2d> corners;
  std::array<std::uint8_t, 3> rgb{255, 255, 255};
  std::string legend;
};

inline constexpr std::uint32_t kMinPictureSide = 600;  // px, the long side at least

// Heights over [low, high] (clamped beyond), unknown cells light grey.
ImageRGB8 height_picture(const HeightMap& map, float low, float high,
                         const std::vector<MapOutline>& outlines = {});
// Free, occupied and unknown (map_server's 254, 0 and 205 shades).
ImageRGB8 occupancy_picture(const OccupancyGrid& map, const std::vector<MapOutline>& outlines = {});

// The same pictures as PNG files, written whole (core/atomic_file.h).
Status write_height_png(const std::string& png_path, const HeightMap& map, float low, float high,
                        const std::vector<MapOutline>& outlines = {});
Status write_occupancy_png(const std::string& png_path, const OccupancyGrid& map,
                           const std::vector<MapOutline>& outlines = {});

}  // namespace stepmap
