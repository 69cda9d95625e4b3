// Searches on 2D occupancy rasters: breadth-first reachability now, A* with the planner.
#pragma once

#include <cstdint>

namespace rotornav {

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
