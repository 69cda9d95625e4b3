#include "rotornav/grid.hpp"

#include "rotornav/neighbourhood.hpp"
#include "rotornav/ray.hpp"
#include "rotornav/tiles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rotornav {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxWindow = 1.0;  // m: deeper windows would reach other walls and cost time

inline std::int64_t cell_of(double v, double cell) {
  return static_cast<std::int64_t>(std::floor(v / cell));
}

}  // namespace

HitGrid::HitGrid(double cell_m) : cell_(cell_m) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m))
    throw std::invalid_argument("grid cell size must be a positive number of metres");
}

HitGrid::HitGrid(const HitGrid& o)
    : cell_(o.cell_), free_ratio_(o.free_ratio_), free_margin_m_(o.free_margin_m_), free_margin_rel_(o.free_margin_rel_), free_min_incidence_rad_(o.free_min_incidence_rad_),
      sided_(o.sided_), side_noise_m_(o.side_noise_m_), side_noise_rel_(o.side_noise_rel_), side_window_m_(o.side_window_m_),
      join_points_(o.join_points_), join_max_step_rel_(o.join_max_step_rel_), join_max_step_m_(o.join_max_step_m_), tx0_(o.tx0_), ty0_(o.ty0_), tnx_(o.tnx_), tny_(o.tny_), tiles_(o.tiles_.size()),
      any_hit_(o.any_hit_), hits_added_(o.hits_added_), min_ix_(o.min_ix_), min_iy_(o.min_iy_), max_ix_(o.max_ix_), max_iy_(o.max_iy_) {
  for (std::size_t k = 0; k < tiles_.size(); ++k)
    if (o.tiles_[k]) tiles_[k] = std::make_unique<Tile>(*o.tiles_[k]);
}

HitGrid& HitGrid::operator=(const HitGrid& o) {
  if (this != &o) *this = HitGrid(o);
  return *this;
}

const HitGrid::Tile* HitGrid::tile(std::int64_t tx, std::int64_t ty) const {
  const std::int64_t i = tx - tx0_, j = ty - ty0_;
  if (i < 0 || j < 0 || i >= tnx_ || j >= tny_) return nullptr;
  return tiles_[static_cast<std::size_t>(j * tnx_ + i)].get();
}

void HitGrid::grow_to(std::int64_t tx, std::int64_t ty) { grow_tile_table(tiles_, tx0_, ty0_, tnx_, tny_, tx, ty); }

HitGrid::Tile& HitGrid::tile_for_write(std::int64_t tx, std::int64_t ty) {
  if (tx < tx0_ || ty < ty0_ || tx >= tx0_ + tnx_ || ty >= ty0_ + tny_ || tnx_ == 0) grow_to(tx, ty);
  auto& slot = tiles_[static_cast<std::size_t>((ty - ty0_) * tnx_ + (tx - tx0_))];
  if (!slot) slot = std::make_unique<Tile>();
  return *slot;
}

std::uint16_t HitGrid::count(std::int64_t ix, std::int64_t iy) const {
  const Tile* t = tile(floor_div(ix, kTile), floor_div(iy, kTile));
  if (t == nullptr) return 0;
  const std::int64_t lx = ix - floor_div(ix, kTile) * kTile, ly = iy - floor_div(iy, kTile) * kTile;
  return t->c[ly * kTile + lx];
}

void HitGrid::set_free_space(double free_ratio, double margin_m, double margin_rel, double min_incidence_rad) {
  if (!(free_ratio >= 0.0) || !(margin_m >= 0.0) || !(margin_rel >= 0.0) || !(min_incidence_rad >= 0.0) ||
      !(min_incidence_rad < 1.5707963267948966) || !std::isfinite(free_ratio + margin_m + margin_rel))
    throw std::invalid_argument("free-space ratio and margins must be finite and non-negative, the incidence in [0, pi/2)");
  free_ratio_ = free_ratio;
  free_margin_m_ = margin_m;
  free_margin_rel_ = margin_rel;
  free_min_incidence_rad_ = min_incidence_rad;
  for (auto& t : tiles_)  // the cells already seen, read with the new ratio
    if (t)
      for (int k = 0; k < kTile * kTile; ++k) t->m[k] = readable(t->c[k], t->p[k]);
}

void HitGrid::set_join(int points, double max_step_rel, double max_step_m) {
  if (points < 0 || !(max_step_rel >= 0.0) || !(max_step_m >= 0.0) || !std::isfinite(max_step_rel + max_step_m))
    throw std::invalid_argument("join points and steps must be finite and non-negative");
  join_points_ = points;
  join_max_step_rel_ = max_step_rel;
  join_max_step_m_ = max_step_m;
}

void HitGrid::set_sides(double noise_m, double noise_rel, double window_m) {
  if (!(noise_m >= 0.0) || !(noise_rel >= 0.0) || !(window_m > 0.0) || !std::isfinite(noise_m + noise_rel + window_m))
    throw std::invalid_argument("sided hits need a finite range noise >= 0 and a neighbourhood window > 0");
  if (any_hit_ && !sided_) throw std::invalid_argument("sides must be set before the first hit");
  sided_ = true;
  side_noise_m_ = noise_m;
  side_noise_rel_ = noise_rel;
  side_window_m_ = window_m;
}

int HitGrid::count_hits(Tile& t, std::int64_t ix, std::int64_t iy, std::uint32_t n) {
  hits_added_ += n;
  const std::int64_t tx = floor_div(ix, kTile), ty = floor_div(iy, kTile);
  const int k = static_cast<int>((iy - ty * kTile) * kTile + (ix - tx * kTile));
  std::uint16_t& c = t.c[k];
  c = static_cast<std::uint16_t>(std::min<std::uint32_t>(kMaxCount, c + n));
  t.m[k] = readable(c, t.p[k]);
  t.max = std::max(t.max, c);
  if (!any_hit_) {
    min_ix_ = max_ix_ = ix;
    min_iy_ = max_iy_ = iy;
    any_hit_ = true;
  } else {
    min_ix_ = std::min(min_ix_, ix);
    max_ix_ = std::max(max_ix_, ix);
    min_iy_ = std::min(min_iy_, iy);
    max_iy_ = std::max(max_iy_, iy);
  }
  return k;
}

void HitGrid::add_hits(std::int64_t ix, std::int64_t iy, std::uint32_t n) {
  if (n == 0) return;
  Tile& t = tile_for_write(floor_div(ix, kTile), floor_div(iy, kTile));
  const int k = count_hits(t, ix, iy, n);
  for (auto& side : t.side) side[k] = static_cast<std::uint16_t>(std::min<std::uint32_t>(kMaxCount, side[k] + n));
}

void HitGrid::add_sided_hit(std::int64_t ix, std::int64_t iy, double fx, double fy) {
  Tile& t = tile_for_write(floor_div(ix, kTile), floor_div(iy, kTile));
  const int k = count_hits(t, ix, iy, 1);
  if (t.axis[k] == 0) t.axis[k] = axis_code(fx, fy);
  t.mean2[0][k] += static_cast<float>(fx * fx - fy * fy), t.mean2[1][k] += static_cast<float>(2.0 * fx * fy);
  // The mean axis from its doubled angle by the half-angle formulas, whichever of the two is
  // well conditioned, turned to the axis code's side: worked out once per hit here instead of
  // at every ray that meets the cell. sqrt, not hypot: the sums are far from overflow.
  const double sx = t.mean2[0][k], sy = t.mean2[1][k], s = std::sqrt(sx * sx + sy * sy);
  double ux = 0.0, uy = 0.0;
  if (s > 0.0) {
    if (sx >= 0.0) ux = s + sx, uy = sy;
    else ux = sy, uy = s - sx;
    turn_to_axis(t.axis[k], ux, uy);
  }
  t.face[0][k] = ux, t.face[1][k] = uy;
  std::uint16_t& side = t.side[side_of(t.axis[k], fx, fy)][k];
  if (side < kMaxCount) ++side;
}

[[gnu::always_inline]] inline int HitGrid::ray_side_at(const Tile& t, int k, double dx, double dy) {
  const double ux = t.face[0][k], uy = t.face[1][k];
  if (ux == 0.0 && uy == 0.0) return side_of(t.axis[k], -dx, -dy);
  return side_met(ux, uy, dx, dy);
}

[[gnu::always_inline]] inline std::uint16_t HitGrid::side_count(const Tile& t, int k, double dx, double dy) {
  // No axis: hits from add_hits alone, counted for both sides alike.
  return t.side[t.axis[k] == 0 ? 0 : ray_side_at(t, k, dx, dy)][k];
}

[[gnu::always_inline]] inline std::uint16_t HitGrid::facing(const Tile& t, int k, double dx, double dy) const {
  if (!sided_ || t.m[k] == 0) return t.m[k];
  return std::min(t.m[k], side_count(t, k, dx, dy));
}

std::uint16_t HitGrid::facing_count(std::int64_t ix, std::int64_t iy, double dx, double dy) const {
  const Tile* t = tile(floor_div(ix, kTile), floor_div(iy, kTile));
  if (t == nullptr) return 0;
  const std::int64_t lx = ix - floor_div(ix, kTile) * kTile, ly = iy - floor_div(iy, kTile) * kTile;
  const int k = static_cast<int>(ly * kTile + lx);
  return sided_ ? side_count(*t, k, dx, dy) : t->c[k];
}

std::size_t HitGrid::integrate(double x, double y, double psi, double angle_min, double increment,
                               const double* ranges, std::size_t n, double range_min,
                               double range_max) {
  std::size_t added = 0;
  auto valid = [&](std::size_t i) { return std::isfinite(ranges[i]) && ranges[i] >= range_min && ranges[i] <= range_max; };
  // Each beam's unit vector, kept for the crossings below.
  std::vector<double> ux(free_ratio_ > 0.0 ? n : 0), uy(ux.size());
  // Sided grids: each return's surface normal from its neighbourhood along the scan, facing
  // the sensor (facing_normal), kept for the joining hits below.
  std::vector<Neighbourhood> hoods;
  if (sided_)
    hoods = scan_neighbourhoods(psi, angle_min, increment, ranges, n, range_min, range_max, side_noise_m_,
                                side_noise_rel_, side_window_m_);
  std::vector<double> nx(hoods.size()), ny(hoods.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid(i)) continue;
    const double r = ranges[i];
    double c, sn;
    if (sided_) {
      c = hoods[i].ex, sn = hoods[i].ey;  // the neighbourhoods computed it, from the same angle
    } else {
      const double a = psi + angle_min + static_cast<double>(i) * increment;
      c = std::cos(a), sn = std::sin(a);
    }
    if (!ux.empty()) ux[i] = c, uy[i] = sn;
    if (sided_) {
      facing_normal(hoods[i], c, sn, nx[i], ny[i]);
      add_sided_hit(cell_of(x + r * c, cell_), cell_of(y + r * sn, cell_), nx[i], ny[i]);
    } else {
      add_hits(cell_of(x + r * c, cell_), cell_of(y + r * sn, cell_), 1);
    }
    ++added;
  }
  for (std::size_t i = 0; join_points_ > 0 && i + 1 < n; ++i) {
    if (!valid(i) || !valid(i + 1)) continue;
    const double r0 = ranges[i], r1 = ranges[i + 1];
    if (std::abs(r1 - r0) > join_max_step_rel_ * std::min(r0, r1) + join_max_step_m_) continue;  // an edge, not one surface
    for (int j = 1; j <= join_points_; ++j) {
      const double w = static_cast<double>(j) / (join_points_ + 1), r = r0 + w * (r1 - r0);
      const double a = psi + angle_min + (static_cast<double>(i) + w) * increment;
      const double c = std::cos(a), sn = std::sin(a);
      if (sided_) add_sided_hit(cell_of(x + r * c, cell_), cell_of(y + r * sn, cell_), nx[i], ny[i]);
      else add_hits(cell_of(x + r * c, cell_), cell_of(y + r * sn, cell_), 1);
      ++added;
    }
  }
  if (free_ratio_ > 0.0) {  // after the hits, so that this scan's own tiles exist
    constexpr std::size_t k = 4;  // the incidence from the returns k beams either side: less noisy than the next ones
    const double max_cot = free_min_incidence_rad_ > 0.0 ? 1.0 / std::tan(free_min_incidence_rad_) : kInf;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = ranges[i];
      if (!valid(i)) continue;
      if (std::isfinite(max_cot)) {
        if (i < k || i + k >= n || !valid(i - k) || !valid(i + k)) continue;
        // |dr/dtheta| / r is the cotangent of the incidence angle: a beam that grazes a
        // surface runs along its noisy band before it ends, and would wear it away.
        if (std::abs(ranges[i + k] - ranges[i - k]) / (2.0 * k * std::abs(increment) * r) > max_cot) continue;
      }
      cross(x, y, ux[i], uy[i], r - free_margin_m_ - free_margin_rel_ * r);
    }
  }
  return added;
}

template <class Enter, class Visit>
void HitGrid::walk(double ox, double oy, double dx, double dy, double t1, double& t_limit, Enter&& enter,
                   Visit&& visit) const {
  if (tnx_ == 0 || !(t1 > 0.0)) return;
  const double L = cell_ * kTile;  // tile side, m
  double t0 = 0.0;
  if (!clip_ray_to_box(ox, oy, dx, dy, tx0_ * L, ty0_ * L, (tx0_ + tnx_) * L, (ty0_ + tny_) * L, t0, t1)) return;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  // Parameter t at which the ray crosses the far side of index i along one axis (spacing `size`).
  auto far_side = [](double o, double d, std::int64_t i, double size) {
    return d > 0 ? ((i + 1) * size - o) / d : d < 0 ? (i * size - o) / d : kInf;
  };
  const double cdx = dx != 0.0 ? cell_ / std::abs(dx) : kInf, cdy = dy != 0.0 ? cell_ / std::abs(dy) : kInf;
  // A tile is kTile cells, a power of two: the same values as L / |d|, without the division.
  const double tdx = kTile * cdx, tdy = kTile * cdy;
  // Outer walk over tiles; inside an accepted tile, an inner walk over its cells. Skipped
  // tiles (most of free space) cost one step each.
  std::int64_t tx = std::clamp(cell_of(ox + dx * t0, L), tx0_, tx0_ + tnx_ - 1);
  std::int64_t ty = std::clamp(cell_of(oy + dy * t0, L), ty0_, ty0_ + tny_ - 1);
  double tmx = far_side(ox, dx, tx, L), tmy = far_side(oy, dy, ty, L);
  double t_enter = t0;
  while (true) {
    const double t_exit = std::min({tmx, tmy, t1});
    const Tile* t = tile(tx, ty);
    if (t != nullptr && enter(*t)) {
      const std::int64_t bx = tx * kTile, by = ty * kTile;
      std::int64_t ix = std::clamp(cell_of(ox + dx * t_enter, cell_), bx, bx + kTile - 1);
      std::int64_t iy = std::clamp(cell_of(oy + dy * t_enter, cell_), by, by + kTile - 1);
      double cmx = far_side(ox, dx, ix, cell_), cmy = far_side(oy, dy, iy, cell_);
      double t_cell = t_enter;  // where the ray entered the current cell
      while (true) {
        if (!visit(*t, static_cast<int>((iy - by) * kTile + (ix - bx)), ix, iy, t_cell)) return;
        const double t_next = std::min(cmx, cmy);
        if (t_next > t_exit || t_next > t_limit) break;
        t_cell = t_next;
        if (cmx < cmy) {
          ix += sx;
          cmx += cdx;
          if (ix < bx || ix >= bx + kTile) break;
        } else {
          iy += sy;
          cmy += cdy;
          if (iy < by || iy >= by + kTile) break;
        }
      }
    }
    if (t_exit >= t1 || t_exit > t_limit) return;
    t_enter = t_exit;
    if (tmx < tmy) {
      tx += sx;
      tmx += tdx;
      if (tx < tx0_ || tx >= tx0_ + tnx_) return;
    } else {
      ty += sy;
      tmy += tdy;
      if (ty < ty0_ || ty >= ty0_ + tny_) return;
    }
  }
}

void HitGrid::cross(double ox, double oy, double dx, double dy, double t_free) {
  double no_limit = kInf;
  // Only allocated tiles: crossings elsewhere change nothing the map reads. The walk is
  // const; the tiles it hands out are this grid's own.
  walk(ox, oy, dx, dy, t_free, no_limit, [](const Tile&) { return true; },
       [this](const Tile& t, int k, std::int64_t, std::int64_t, double) {
         Tile& w = const_cast<Tile&>(t);
         w.p[k] = w.p[k] < kMaxCount ? static_cast<std::uint16_t>(w.p[k] + 1) : w.p[k];
         w.m[k] = readable(w.c[k], w.p[k]);
         return true;
       });
}

double HitGrid::cast_one(double ox, double oy, double dx, double dy, double max_range_m,
                         std::uint16_t threshold, double window_m, double window_rel, int recentre) const {
  // A band: the first cell at or over threshold and the hit-weighted sums over the depth
  // window after it. Two are followed: of all the hits, and of the hits facing the ray (the
  // same band on a grid without sides).
  struct Band {
    bool found = false;
    double t_first = 0.0, window = 0.0, sum_w = 0.0, sum_wt = 0.0;
  };
  Band all, own;
  const double f_end = recentre > 0 ? 1.5 : 1.0;  // the walk reaches this many windows past a band's start
  double t_end = kInf;
  double first_only = -1.0;  // with no window: the first cell's range
  // With recentring, the cells' feet and counts up to half a window deeper as well, for the
  // centred windows. On the stack (a heap buffer cost a third of the cast):
  // a ray crosses at most sqrt(2) * 1.5 m / cell + 2 cells in 1.5 windows, 2124 for the
  // settings' smallest cell (1 mm); with smaller cells the cells past the buffer are left out.
  constexpr std::size_t kKept = 2124;
  double kept_foot[kKept];
  std::uint16_t kept_all[kKept], kept_own[kKept];
  std::size_t kept = 0;
  auto enter_band = [&](Band& b, double foot, double t_cell) {
    b.window = std::min(window_m + window_rel * std::max(foot, 0.0), kMaxWindow);
    b.found = true;
    b.t_first = t_cell;
  };
  walk(ox, oy, dx, dy, max_range_m, t_end, [&](const Tile& t) { return t.max >= threshold; },
       [&](const Tile& t, int k, std::int64_t ix, std::int64_t iy, double t_cell) {
         const std::uint16_t c = hits(t, k);
         if (c < threshold) return true;
         const double foot = ((ix + 0.5) * cell_ - ox) * dx + ((iy + 0.5) * cell_ - oy) * dy;
         if (!all.found) {
           enter_band(all, foot, t_cell);
           if (all.window <= 0.0) {
             first_only = std::max(foot, 0.0);
             return false;
           }
           t_end = t_cell + f_end * all.window;
         }
         std::uint16_t o = facing(t, k, dx, dy);  // c itself on a grid without sides
         if (o < threshold) o = 0;
         // The ray's own band must start within the first band's window: past it, the ray
         // crossed hits none of which face it, a face the map has not seen.
         if (o > 0 && !own.found && t_cell <= all.t_first + all.window) {
           enter_band(own, foot, t_cell);
           t_end = std::max(t_end, t_cell + f_end * own.window);
         }
         if (t_cell <= all.t_first + all.window) all.sum_w += c, all.sum_wt += c * foot;
         if (own.found && t_cell <= own.t_first + own.window) own.sum_w += o, own.sum_wt += o * foot;
         if (recentre > 0 && kept < kKept) {
           kept_foot[kept] = foot;
           kept_all[kept] = c;
           kept_own[kept] = o;
           ++kept;
         }
         return true;
       });
  if (first_only >= 0.0) return first_only <= max_range_m ? first_only : kInf;
  if (!all.found) return kInf;
  const bool use_own = own.found;
  const Band& b = use_own ? own : all;
  const std::uint16_t* weights = use_own ? kept_own : kept_all;
  double r = b.sum_wt / b.sum_w;
  // Mean shift: the window centred on the last mean, and the mean over it again.
  for (int it = 0; it < recentre; ++it) {
    double w = 0.0, wt = 0.0;
    for (std::size_t j = 0; j < kept; ++j)
      if (std::abs(kept_foot[j] - r) <= 0.5 * b.window) {
        w += weights[j];
        wt += weights[j] * kept_foot[j];
      }
    if (w <= 0.0) break;  // no cell within half a window of the mean (cells far apart): keep it
    const double moved = wt / w - r;
    r += moved;
    if (std::abs(moved) < 1e-4) break;  // a tenth of a millimetre: converged
  }
  r = std::max(r, 0.0);
  return r <= max_range_m ? r : kInf;
}

void HitGrid::virtual_scan(double x, double y, const double* angles_rad, std::size_t n,
                           double max_range_m, std::uint16_t threshold, double* out_m,
                           double window_m, double window_rel, int recentre) const {
  if (threshold == 0) throw std::invalid_argument("virtual scan threshold must be at least 1 hit");
  if (recentre < 0) throw std::invalid_argument("virtual scan recentre steps must be 0 or more");
  for (std::size_t i = 0; i < n; ++i)
    out_m[i] = cast_one(x, y, std::cos(angles_rad[i]), std::sin(angles_rad[i]), max_range_m, threshold, window_m,
                        window_rel, recentre);
}

void HitGrid::window(std::int64_t ix0, std::int64_t iy0, int nx, int ny, std::uint16_t* out, int factor) const {
  if (factor < 1) throw std::invalid_argument("window factor must be at least 1");
  std::fill(out, out + static_cast<std::size_t>(nx) * ny, std::uint16_t{0});
  for_each_hit(1, ix0 * factor, iy0 * factor, (ix0 + nx) * factor - 1, (iy0 + ny) * factor - 1,
               [&](std::int64_t ix, std::int64_t iy, std::uint16_t c) {
                 std::uint16_t& o = out[static_cast<std::size_t>(floor_div(iy, factor) - iy0) * nx + (floor_div(ix, factor) - ix0)];
                 o = std::max(o, c);
               });
}

void HitGrid::coarsen(int factor, std::uint16_t threshold, std::int64_t cx0, std::int64_t cy0,
                      int cnx, int cny, std::uint8_t* out, std::uint32_t min_hits, bool free_space) const {
  if (factor < 1) throw std::invalid_argument("coarsening factor must be at least 1");
  if (threshold == 0) throw std::invalid_argument("coarsening threshold must be at least 1 hit");
  const std::size_t n = static_cast<std::size_t>(cnx) * cny;
  std::fill(out, out + n, 0);
  std::vector<std::uint32_t> sum(min_hits > 1 ? n : 0, 0);
  for_each_hit(threshold, cx0 * factor, cy0 * factor, (cx0 + cnx) * factor - 1, (cy0 + cny) * factor - 1,
               [&](std::int64_t ix, std::int64_t iy, std::uint16_t c) {
                 const std::int64_t cx = floor_div(ix, factor) - cx0, cy = floor_div(iy, factor) - cy0;
                 const std::size_t k = static_cast<std::size_t>(cy) * cnx + cx;
                 if (min_hits <= 1) out[k] = 1;
                 else if ((sum[k] += c) >= min_hits) out[k] = 1;
               }, free_space);
}

std::size_t HitGrid::allocated_tiles() const {
  return static_cast<std::size_t>(std::count_if(tiles_.begin(), tiles_.end(), [](const auto& p) { return p != nullptr; }));
}

}  // namespace rotornav
