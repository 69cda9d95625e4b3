// The paper's occupancy grid: square cells holding laser hit counts, stored in tiles that
// are allocated as the vehicle meets unseen space, so the map has no fixed extent.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace rotornav {

class HitGrid {
 public:
  static constexpr int kTileBits = 4;               // tiles of 16 x 16 cells
  static constexpr int kTile = 1 << kTileBits;
  static constexpr std::uint16_t kMaxCount = 65535;  // counts saturate here

  explicit HitGrid(double cell_m);
  HitGrid(const HitGrid& other);  // a deep copy: snapshots of the map
  HitGrid& operator=(const HitGrid& other);
  HitGrid(HitGrid&&) = default;
  HitGrid& operator=(HitGrid&&) = default;

  double cell_m() const { return cell_; }

  // Cell (ix, iy) covers x in [ix * cell, (ix + 1) * cell), y likewise: the grid is
  // aligned to the global origin.
  std::uint16_t count(std::int64_t ix, std::int64_t iy) const;
  void add_hits(std::int64_t ix, std::int64_t iy, std::uint32_t n);

  // Adds one hit at the end point of each valid beam of a scan taken from pose
  // (x, y, psi); beam i points at psi + angle_min + i * increment. A beam is valid when
  // its range is finite and in [range_min, range_max]. Returns the number of hits added.
  std::size_t integrate(double x, double y, double psi, double angle_min, double increment,
                        const double* ranges, std::size_t n, double range_min, double range_max);

  // Casts n rays from (x, y) at global angles angles_rad[i] to the first cell whose count
  // reaches threshold; out_m[i] is the distance along the ray to the foot of that cell's
  // centre, or +inf when none lies within max_range_m.
  void virtual_scan(double x, double y, const double* angles_rad, std::size_t n,
                    double max_range_m, std::uint16_t threshold, double* out_m) const;

  // Hit counts of the window of nx x ny cells starting at cell (ix0, iy0), row-major with
  // row 0 at iy0 (the lowest y); zero where nothing was seen.
  void window(std::int64_t ix0, std::int64_t iy0, int nx, int ny, std::uint16_t* out) const;

  // Marks coarse cells of factor x factor fine cells that hold a cell whose count reaches
  // threshold, in the window of cnx x cny coarse cells from coarse cell (cx0, cy0);
  // out is row-major with row 0 at cy0. Only allocated tiles are visited.
  void coarsen(int factor, std::uint16_t threshold, std::int64_t cx0, std::int64_t cy0, int cnx,
               int cny, std::uint8_t* out) const;

  // Cells ever hit span [min_ix, max_ix] x [min_iy, max_iy]; empty() until the first hit.
  bool empty() const { return !any_hit_; }
  std::int64_t min_ix() const { return min_ix_; }
  std::int64_t min_iy() const { return min_iy_; }
  std::int64_t max_ix() const { return max_ix_; }
  std::int64_t max_iy() const { return max_iy_; }
  std::size_t allocated_tiles() const;

 private:
  struct Tile {
    std::uint16_t c[kTile * kTile] = {};
    std::uint16_t max = 0;  // the largest count in the tile: lets rays skip whole tiles
  };
  const Tile* tile(std::int64_t tx, std::int64_t ty) const;
  Tile& tile_for_write(std::int64_t tx, std::int64_t ty);
  void grow_to(std::int64_t tx, std::int64_t ty);
  double cast_one(double x, double y, double dx, double dy, double max_range_m,
                  std::uint16_t threshold) const;

  double cell_;
  // Tile (tx, ty) lives at tiles_[(ty - ty0_) * tnx_ + (tx - tx0_)] when inside the table.
  std::int64_t tx0_ = 0, ty0_ = 0;
  std::int64_t tnx_ = 0, tny_ = 0;
  std::vector<std::unique_ptr<Tile>> tiles_;
  bool any_hit_ = false;
  std::int64_t min_ix_ = 0, min_iy_ = 0, max_ix_ = -1, max_iy_ = -1;
};

}  // namespace rotornav
