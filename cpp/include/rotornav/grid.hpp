// The paper's occupancy grid: square cells holding laser hit counts, stored in tiles that
// are allocated as the vehicle meets unseen space, so the map has no fixed extent.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "rotornav/tiles.hpp"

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

  // Free-space evidence: with free_ratio > 0, integrate also counts, in every allocated
  // tile a beam crosses, the cells it passes through short of its return (by margin_m +
  // margin_rel * range), and a cell whose hits are at most free_ratio times those
  // crossings reads as free in virtual scans and in coarsen(free_space = true): the range
  // noise that spills hits past an edge is crossed again by later beams. count, window and
  // the planner's clearance look-ups keep the raw hits. 0: hit counts alone, as in the paper. Beams
  // that meet their surface at less than min_incidence_rad cross nothing: they run along
  // its noisy band before they end.
  void set_free_space(double free_ratio, double margin_m, double margin_rel, double min_incidence_rad);

  // Sided hits: once set, each hit also counts for the side of its surface the beam came
  // from. Each return's surface normal comes from its neighbourhood along its scan (see
  // scan_neighbourhoods, with the range noise noise_m + noise_rel * range and a neighbourhood
  // of window_m), turned to face the sensor. A cell keeps an axis (its first hit's normal)
  // and two counts, of the hits whose normals face along the axis and against it, and the
  // hits' mean axis: a ray takes its side from the mean (one return's normal errs by 5 to 20
  // deg), so that a ray meeting a wall at a slant reads the same side in every cell of it.
  // A windowed virtual ray reads the count of its own side, so that a wall seen from both
  // sides is two surfaces, each met from its own side, and not one band of hits with the far
  // face in it; where none of the hits in a ray's window face it (a face the map has not
  // seen), it reads them all.
  void set_sides(double noise_m, double noise_rel, double window_m);

  // Joined returns: with points > 0, integrate also adds, between two consecutive valid
  // returns whose ranges differ by at most max_step_rel times the nearer plus max_step_m
  // (one surface), `points` hits at bearings evenly between theirs and linearly
  // interpolated ranges, so that a surface seen through sparse beams is drawn whole.
  void set_join(int points, double max_step_rel, double max_step_m);

  // Cell (ix, iy) covers x in [ix * cell, (ix + 1) * cell), y likewise: the grid is
  // aligned to the global origin.
  std::uint16_t count(std::int64_t ix, std::int64_t iy) const;
  // n hits that face every way (they count for both sides of a sided grid).
  void add_hits(std::int64_t ix, std::int64_t iy, std::uint32_t n);
  // The hits of cell (ix, iy) that a ray along (dx, dy) meets from its side: count() for a
  // grid without sides.
  std::uint16_t facing_count(std::int64_t ix, std::int64_t iy, double dx, double dy) const;

  // Adds one hit at the end point of each valid beam of a scan taken from pose
  // (x, y, psi), and the joining hits (set_join); beam i points at psi + angle_min + i *
  // increment. A beam is valid when its range is finite and in [range_min, range_max].
  // Returns the number of hits added.
  std::size_t integrate(double x, double y, double psi, double angle_min, double increment,
                        const double* ranges, std::size_t n, double range_min, double range_max);

  // Casts n rays from (x, y) at global angles angles_rad[i] to the first cell whose count
  // reaches threshold; out_m[i] is the distance along the ray to the foot of that cell's
  // centre, or +inf when none lies within max_range_m. With a window (window_m +
  // window_rel * that distance, at most 1 m) > 0 the range is the hit-weighted mean foot of the cells
  // at or over threshold within the window past the first one's entry: the middle of a
  // wall that noisy scans drew thick, rather than its near edge. recentre > 0 then moves
  // the window, this many times, to be centred on the last mean and takes the mean again
  // (a mean shift): a window that starts at a stray hit in front of the band, or reaches a
  // second surface behind a corner, is pulled to the band's middle.
  void virtual_scan(double x, double y, const double* angles_rad, std::size_t n,
                    double max_range_m, std::uint16_t threshold, double* out_m,
                    double window_m = 0.0, double window_rel = 0.0, int recentre = 0) const;

  // One virtual ray along the unit direction (dx, dy); see virtual_scan.
  double cast_one(double x, double y, double dx, double dy, double max_range_m,
                  std::uint16_t threshold, double window_m = 0.0, double window_rel = 0.0,
                  int recentre = 0) const;

  // The cells the tile table spans (every hit lies inside): [ix0, ix1) x [iy0, iy1).
  void extent(std::int64_t& ix0, std::int64_t& iy0, std::int64_t& ix1, std::int64_t& iy1) const {
    ix0 = tx0_ * kTile, iy0 = ty0_ * kTile, ix1 = (tx0_ + tnx_) * kTile, iy1 = (ty0_ + tny_) * kTile;
  }

  // Hit counts of the window of nx x ny cells of factor x factor fine cells (the largest
  // count among them) starting at such cell (ix0, iy0), row-major with row 0 at iy0 (the
  // lowest y); zero where nothing was seen. Only allocated tiles are visited.
  void window(std::int64_t ix0, std::int64_t iy0, int nx, int ny, std::uint16_t* out, int factor = 1) const;

  // Marks coarse cells of factor x factor fine cells whose fine cells at or over threshold
  // hold at least min_hits hits together, in the window of cnx x cny coarse cells from
  // coarse cell (cx0, cy0); out is row-major with row 0 at cy0. Only allocated tiles are visited.
  void coarsen(int factor, std::uint16_t threshold, std::int64_t cx0, std::int64_t cy0, int cnx,
               int cny, std::uint8_t* out, std::uint32_t min_hits = 1, bool free_space = false) const;

  // Calls fn(ix, iy, count) for every cell at or over threshold inside the cell window
  // [ix0, ix1] x [iy0, iy1]; only allocated tiles that overlap it are visited. With
  // free_space, cells that read as free (see set_free_space) count 0: the scan matcher's
  // view (and A*'s); without, the raw hits: the clearance checks', on the safe side.
  template <class Fn>
  void for_each_hit(std::uint16_t threshold, std::int64_t ix0, std::int64_t iy0, std::int64_t ix1,
                    std::int64_t iy1, Fn&& fn, bool free_space = false) const {
    for_each_hit_until(threshold, ix0, iy0, ix1, iy1, [](std::int64_t, std::int64_t) { return true; },
                       [&](std::int64_t ix, std::int64_t iy, std::uint16_t c) { fn(ix, iy, c); return true; }, free_space);
  }

  // The same over the tiles that keep(bx, by) accepts (bx, by: the tile's first cell), until
  // fn returns false; returns whether it ran to the end. For tests that stop at the first hit
  // found (a disc's sweep) and can tell which tiles no such hit lies in. The tiles are those
  // that overlap the window, in the table's order (a small window of a large building visits
  // a few tiles, not the table).
  template <class Keep, class Fn>
  bool for_each_hit_until(std::uint16_t threshold, std::int64_t ix0, std::int64_t iy0, std::int64_t ix1,
                          std::int64_t iy1, Keep&& keep, Fn&& fn, bool free_space = false) const {
    const std::int64_t j0 = std::max<std::int64_t>(0, floor_div(iy0, kTile) - ty0_);
    const std::int64_t j1 = std::min<std::int64_t>(tny_ - 1, floor_div(iy1, kTile) - ty0_);
    const std::int64_t i0 = std::max<std::int64_t>(0, floor_div(ix0, kTile) - tx0_);
    const std::int64_t i1 = std::min<std::int64_t>(tnx_ - 1, floor_div(ix1, kTile) - tx0_);
    for (std::int64_t j = j0; j <= j1; ++j) {
      const std::int64_t by = (ty0_ + j) * kTile;
      for (std::int64_t i = i0; i <= i1; ++i) {
        const std::int64_t bx = (tx0_ + i) * kTile;
        const Tile* t = tiles_[static_cast<std::size_t>(j * tnx_ + i)].get();
        if (t == nullptr || t->max < threshold || !keep(bx, by)) continue;
        for (int ly = 0; ly < kTile; ++ly)
          for (int lx = 0; lx < kTile; ++lx) {
            const std::uint16_t c = free_space ? hits(*t, ly * kTile + lx) : t->c[ly * kTile + lx];
            const std::int64_t ix = bx + lx, iy = by + ly;
            if (c >= threshold && ix >= ix0 && ix <= ix1 && iy >= iy0 && iy <= iy1 && !fn(ix, iy, c)) return false;
          }
      }
    }
    return true;
  }

  // Cells ever hit span [min_ix, max_ix] x [min_iy, max_iy]; empty() until the first hit.
  bool empty() const { return !any_hit_; }
  std::int64_t min_ix() const { return min_ix_; }
  std::int64_t min_iy() const { return min_iy_; }
  std::int64_t max_ix() const { return max_ix_; }
  std::int64_t max_iy() const { return max_iy_; }
  std::size_t allocated_tiles() const;
  // Hits added so far (saturated ones included): tells a cache built from the grid its age.
  std::uint64_t hits_added() const { return hits_added_; }

 private:
  struct Tile {
    std::uint16_t c[kTile * kTile] = {};
    std::uint16_t p[kTile * kTile] = {};  // beams that crossed the cell (with free_ratio > 0)
    std::uint16_t m[kTile * kTile] = {};  // the count as the map reads it (readable(c, p)), kept so that rays read one array
    std::uint16_t max = 0;  // the largest count in the tile: lets rays skip whole tiles
    std::uint8_t axis[kTile * kTile] = {};      // sided grids: the cell's surface axis, 1..255 over [0, pi); 0: none yet
    std::uint16_t side[2][kTile * kTile] = {};  // ... and its hits whose normals face along the axis [0] and against it [1]
    float mean2[2][kTile * kTile] = {};  // ... and the sum of its hits' normals at twice their angle (cos, sin): their mean axis
    double face[2][kTile * kTile] = {};  // ... that mean axis as a vector on the axis code's side (0, 0: none), kept for the rays
  };
  // The side that a ray along (dx, dy) meets at cell k of t: that of (-dx, -dy) about the
  // cell's mean axis.
  static int ray_side_at(const Tile& t, int k, double dx, double dy);
  // One hit at cell (ix, iy) of a surface whose normal, turned to face the sensor, is (fx, fy).
  void add_sided_hit(std::int64_t ix, std::int64_t iy, double fx, double fy);
  // The raw hits of cell k of t on the side a ray along (dx, dy) meets.
  static std::uint16_t side_count(const Tile& t, int k, double dx, double dy);
  // The count a ray along (dx, dy) reads at cell k of t: the readable count, of its side.
  std::uint16_t facing(const Tile& t, int k, double dx, double dy) const;
  // Bookkeeping of one more hit at (ix, iy): the count and its readable copy, the tile's
  // maximum, the hit extent; returns the cell's index in its tile.
  int count_hits(Tile& t, std::int64_t ix, std::int64_t iy, std::uint32_t n);
  // A cell's count as the map reads it: 0 where crossings outweigh the hits.
  std::uint16_t readable(std::uint16_t c, std::uint16_t p) const {
    return free_ratio_ > 0.0 && c <= free_ratio_ * p ? 0 : c;
  }
  std::uint16_t hits(const Tile& t, int k) const { return t.m[k]; }
  // Counts the cells a beam from (ox, oy) along (dx, dy) crosses up to t_free (m), in
  // allocated tiles only.
  void cross(double ox, double oy, double dx, double dy, double t_free);
  // The walk of a ray from (ox, oy) along the unit (dx, dy) for t in [0, t1], clipped to the
  // tile table: tile by tile, and through the cells of each allocated tile that enter(tile)
  // accepts, calling visit(tile, k, ix, iy, t_cell) in order (k: the cell's index in the
  // tile, t_cell: where the ray entered it). It ends at t1, once past t_limit (which visit
  // may lower), when visit returns false, or where the ray leaves the table. Defined in
  // grid.cpp, its only user.
  template <class Enter, class Visit>
  void walk(double ox, double oy, double dx, double dy, double t1, double& t_limit, Enter&& enter, Visit&& visit) const;
  const Tile* tile(std::int64_t tx, std::int64_t ty) const;
  Tile& tile_for_write(std::int64_t tx, std::int64_t ty);
  void grow_to(std::int64_t tx, std::int64_t ty);
  double cell_;
  double free_ratio_ = 0.0, free_margin_m_ = 0.0, free_margin_rel_ = 0.0, free_min_incidence_rad_ = 0.0;
  bool sided_ = false;
  double side_noise_m_ = 0.0, side_noise_rel_ = 0.0, side_window_m_ = 0.0;
  int join_points_ = 0;
  double join_max_step_rel_ = 0.0, join_max_step_m_ = 0.0;
  // Tile (tx, ty) lives at tiles_[(ty - ty0_) * tnx_ + (tx - tx0_)] when inside the table.
  std::int64_t tx0_ = 0, ty0_ = 0;
  std::int64_t tnx_ = 0, tny_ = 0;
  std::vector<std::unique_ptr<Tile>> tiles_;
  bool any_hit_ = false;
  std::uint64_t hits_added_ = 0;
  std::int64_t min_ix_ = 0, min_iy_ = 0, max_ix_ = -1, max_iy_ = -1;
};

}  // namespace rotornav
