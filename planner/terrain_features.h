#pragma once
// Steps and box tops from a height map (paper 000, section VI's future work): the map's raised
// flat regions (connected cells within a height tolerance of their neighbours, above the floor),
// each with its height, area and oriented extent; and, along a heading, the stair steps that the
// regions form: each step's rise over the one before and its depth along the heading.
#include <vector>

#include "stepmap/core/height_map.h"

namespace stepmap {

struct FlatRegion {
  double height = 0;             // mean [m]
  double area = 0;               // [m^2]
  double cx = 0, cy = 0;         // centroid [m]
  double length = 0, width = 0;  // extent along its major and minor axes [m]
  double orientation = 0;        // major axis heading [rad], in (-pi/2, pi/2]
  std::size_t cells = 0;
};

struct TerrainFeatureOptions {
  double floor_height = 0.02;    // regions at or below are floor
  double neighbour_step = 0.01;  // cells within this of a neighbour belong to its region [m]
  double min_area = 0.02;        // smaller regions are noise [m^2]
  // The part of a cell, per axis, whose highest point the cell holds: 1 for a max-height map of
  // dense points (the depth path's), (s - 1) / s for a map of the maximum over s x s samples a
  // cell (the simulator's truth maps), 0 for a map sampled at cell centres. A region is then the
  // set of cells whose centre lies in the top grown by that square (the cells straddling its
  // edges), and its extents are those of the rectangle whose grown outline has the region's
  // second moments. Unbiased over where the edges fall against the cells; an edge on a cell
  // boundary comes out short by up to the growth.
  double cell_coverage = 1.0;
};

// Raised flat regions, largest first.
std::vector<FlatRegion> flat_regions(const HeightMap& map,
                                     const TerrainFeatureOptions& options = {});

struct StairStep {
  double rise = 0;    // height over the previous step (the floor for the first) [m]
  double height = 0;  // above the floor [m]
  double depth = 0;   // extent along the heading [m]
  double width = 0;   // extent across it [m]
};

// The stair steps met walking from (x, y) along `heading`: raised regions whose centroid lies
// within `corridor` of that line, ordered by distance, each higher than the one before.
std::vector<StairStep> stair_steps(const std::vector<FlatRegion>& regions, double x, double y,
                                   double heading, double corridor = 0.5);

}  // namespace stepmap
