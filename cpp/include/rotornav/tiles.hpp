// Helpers for the sparse tile tables of the grids: tiles of cells (or blocks) aligned to the
// global origin, allocated where data arrives, in a table that grows to take them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

namespace rotornav {

// a / b rounded towards minus infinity (b > 0): the tile of a cell index, negative ones too.
inline std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

// Grows the table of nx x ny tiles whose first is (x0, y0), row-major, so that it holds tile
// (tx, ty): 8 x 8 tiles around the first one, then by at least half the current size on the
// side that overflows (amortised O(1)). The tiles keep their places in the plane.
template <class Tile>
void grow_tile_table(std::vector<std::unique_ptr<Tile>>& tiles, std::int64_t& x0, std::int64_t& y0,
                     std::int64_t& nx, std::int64_t& ny, std::int64_t tx, std::int64_t ty) {
  if (nx == 0) {
    x0 = tx - 4, y0 = ty - 4, nx = ny = 8;
    tiles.clear();
    tiles.resize(64);
    return;
  }
  std::int64_t nx0 = x0, ny0 = y0, nx1 = x0 + nx, ny1 = y0 + ny;
  if (tx < nx0) nx0 = std::min(tx, nx0 - std::max<std::int64_t>(4, nx / 2));
  if (tx >= nx1) nx1 = std::max(tx + 1, nx1 + std::max<std::int64_t>(4, nx / 2));
  if (ty < ny0) ny0 = std::min(ty, ny0 - std::max<std::int64_t>(4, ny / 2));
  if (ty >= ny1) ny1 = std::max(ty + 1, ny1 + std::max<std::int64_t>(4, ny / 2));
  const std::int64_t mx = nx1 - nx0, my = ny1 - ny0;
  std::vector<std::unique_ptr<Tile>> fresh(static_cast<std::size_t>(mx * my));
  for (std::int64_t j = 0; j < ny; ++j)
    for (std::int64_t i = 0; i < nx; ++i)
      fresh[static_cast<std::size_t>((j + y0 - ny0) * mx + (i + x0 - nx0))] = std::move(tiles[static_cast<std::size_t>(j * nx + i)]);
  tiles = std::move(fresh);
  x0 = nx0, y0 = ny0, nx = mx, ny = my;
}

}  // namespace rotornav
