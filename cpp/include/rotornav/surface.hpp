// Straight-surface evidence beside the hit grid, for refining a match's heading by
// point-to-surface distances. Each block of the map keeps its hits' count and summed
// position, and the summed scatter of each hit's neighbourhood along its own scan with that
// scan's range noise taken out (errors in variables): the range noise spreads a scan's hits
// along its beams, so a band of hits drawn from one place leans towards the beams, and the
// scatter with the noise's own share subtracted has the surface's direction again.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "rotornav/tiles.hpp"

namespace rotornav {

// A straight surface near a point: where it passes (the hits' mean) and its unit normal.
struct SurfaceFit {
  double mx = 0.0, my = 0.0;  // the mean of the hits within the window, m (global frame)
  double nx = 0.0, ny = 0.0;  // unit normal (either sign)
  double hits = 0.0;          // hits within the window
  double ratio = 1.0;         // the noise-free scatter across over along: 0 for a straight surface
};

struct HeadingRefinement {
  double psi = 0.0;  // the refined heading, rad
  int points = 0;    // points that met a surface and fell within the gate at the last step
};

class SurfaceMap {
 public:
  // block_m: side of a block (the map's resolution of this evidence); noise_m + noise_rel *
  // range: the laser's range noise, one sigma (what is taken out of each neighbourhood);
  // window_m: the length of a neighbourhood along its scan, m.
  // sided: each block keeps the hits of the two sides of its surface apart (as HitGrid's
  // set_sides), and a fit along a ray reads the side the ray meets.
  SurfaceMap(double block_m, double noise_m, double noise_rel, double window_m, bool sided = false);

  // Adds the hits of one scan taken from (x, y, psi); beam i points at psi + angle_min + i *
  // increment and is valid when finite and within [range_min, range_max].
  void integrate(double x, double y, double psi, double angle_min, double increment,
                 const double* ranges, std::size_t n, double range_min, double range_max);

  // The surface from the blocks around the one holding (qx, qy): k either way, k the nearest
  // whole number to radius_m / side - 1/2 (a square about 2 radius_m wide, at least 3
  // blocks), on the finest level (blocks of block_m, twice, 4, 8 and 16 times that) where
  // that is at most 5 blocks across; on a sided map, both sides' hits.
  SurfaceFit fit(double qx, double qy, double radius_m) const;

  // Refines the heading of a scan taken at (x, y, psi) by Gauss-Newton steps on the
  // distances of its points to the surfaces fitted around them at the starting pose (the
  // position is kept): each distance along the surface's normal is scored in sigmas of the
  // range noise seen along that normal (sigma_m + sigma_rel * range) with surface_sigma_m in
  // quadrature, and points beyond gate sigmas are left out. A surface counts where its
  // window (max(radius_min_m, radius_sigmas * sigma)) holds at least min_hits hits and its
  // ratio is at most max_ratio. Fewer than min_points such points: psi is returned as it is.
  HeadingRefinement refine_heading(double x, double y, double psi, double angle_min, double increment,
                                   const double* ranges, std::size_t n, double range_min, double range_max,
                                   double sigma_m, double sigma_rel, double surface_sigma_m, double gate,
                                   int steps, double radius_min_m, double radius_sigmas, double max_ratio,
                                   double min_hits, int min_points) const;

 private:
  struct Sums {
    double n = 0.0, sx = 0.0, sy = 0.0;       // hits and their summed offset from the block's corner, m
    double txx = 0.0, txy = 0.0, tyy = 0.0;   // summed noise-free neighbourhood scatter, m^2
    void add(const Sums& o) { n += o.n, sx += o.sx, sy += o.sy, txx += o.txx, txy += o.txy, tyy += o.tyy; }
  };
  struct Block {
    Sums side[2];           // a sided map's two sides (neighbourhood.hpp); side[0] alone on a map without
    std::uint8_t axis = 0;  // the block's axis code; 0: none yet
  };
  // The blocks of one size, in tiles of 16 x 16 allocated where hits arrive.
  class Level {
   public:
    explicit Level(double block_m) : block_(block_m) {}
    Level(const Level& other);
    Level& operator=(const Level& other);
    double block_m() const { return block_; }
    Block& block_for_write(std::int64_t bx, std::int64_t by);
    // Calls fn(bx, block) for the allocated blocks bx0..bx1 of row by, tile by tile.
    template <class Fn>
    void for_row(std::int64_t by, std::int64_t bx0, std::int64_t bx1, Fn&& fn) const {
      const std::int64_t ty = floor_div(by, kSide), j = ty - ty0_;
      if (j < 0 || j >= tny_) return;
      const std::int64_t ly = by - ty * kSide;
      for (std::int64_t bx = bx0; bx <= bx1;) {
        const std::int64_t tx = floor_div(bx, kSide), i = tx - tx0_;
        const std::int64_t end = std::min(bx1, tx * kSide + kSide - 1);
        const Tile* t = (i >= 0 && i < tnx_) ? tiles_[static_cast<std::size_t>(j * tnx_ + i)].get() : nullptr;
        if (t != nullptr)
          for (std::int64_t x = bx; x <= end; ++x) fn(x, t->b[ly * kSide + (x - tx * kSide)]);
        bx = end + 1;
      }
    }

   private:
    static constexpr int kSide = 16;
    struct Tile {
      Block b[kSide * kSide];
    };
    void grow_to(std::int64_t tx, std::int64_t ty);
    double block_;
    std::int64_t tx0_ = 0, ty0_ = 0, tnx_ = 0, tny_ = 0;
    std::vector<std::unique_ptr<Tile>> tiles_;
  };
  // Blocks of block_m and 2, 4, 8 and 16 times that: a fit reads the finest level on which its
  // window spans at most kMaxSpan blocks, so that far points' wide windows cost no more than near ones'.
  static constexpr int kLevels = 5, kLevelFactor = 2, kMaxSpan = 5;
  // A fit's window: the blocks within k of block (bx, by) of a level, either way.
  struct Window {
    int level = 0;
    std::int64_t bx = 0, by = 0, k = 1;
    bool operator==(const Window& o) const { return level == o.level && bx == o.bx && by == o.by && k == o.k; }
  };
  Window window_of(double qx, double qy, double radius_m) const;
  // The fit over a window; with a ray direction (not both 0) on a sided map, each block gives
  // the hits of the side the ray meets, or both where the window holds none of that side (a
  // face not seen yet).
  SurfaceFit fit_window(const Window& w, double dx, double dy) const;
  double noise_m_, noise_rel_, window_m_;
  bool sided_;
  std::vector<Level> levels_;
};

}  // namespace rotornav
