// Searches on 2D occupancy rasters: A* (8-connected, no corner cutting), breadth-first
// reachability and region labels.
#pragma once

#include <cstdint>
#include <vector>

namespace rotornav {

struct AStarResult {
  bool found = false;
  double length = 0;              // path length in cells (straight 1, diagonal sqrt 2)
  std::vector<std::int32_t> path; // row, col pairs from start to goal
  std::int64_t expanded = 0;      // nodes taken off the open list
};

// A* over the free cells (blocked == 0) of a rows x cols raster, row-major: 8-connected,
// a straight step costs 1 and a diagonal sqrt(2), and a diagonal step needs both side
// cells free. heuristic 0: Euclidean, 1: octile (both admissible and consistent). With
// ``jump``, jump point search: the same optimal length from far fewer expansions; the path
// is filled in cell by cell between the jump points.
AStarResult astar(const std::uint8_t* blocked, int rows, int cols, int r0, int c0, int r1, int c1,
                  int heuristic, bool jump = false);

// Breadth-first steps from cell (r0, c0) over the free cells (blocked == 0) of a
// rows x cols raster, row-major; 4-connected, or 8-connected without corner cutting
// (a diagonal step needs both side cells free). dist gets the step count of each cell,
// or -1 where unreachable (and everywhere when the start is blocked or outside).
void bfs_steps(const std::uint8_t* blocked, int rows, int cols, int r0, int c0, bool eight,
               std::int32_t* dist);

// Labels the 4-connected regions of free cells 0, 1, 2, ...; blocked cells get -1.
// Returns the number of regions.
int label_regions(const std::uint8_t* blocked, int rows, int cols, std::int32_t* labels);

}  // namespace rotornav
