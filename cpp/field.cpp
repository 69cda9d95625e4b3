#include "rotornav/field.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rotornav {

namespace {

inline std::int64_t cell_floor(double v, double cell) { return static_cast<std::int64_t>(std::floor(v / cell)); }

// The centre of a tile's cell centres, the tile's first cell at index b along one axis (cells of
// c m), and the half-diagonal of those centres: no cell centre of the tile lies farther from it.
inline double tile_centre(std::int64_t b, double c) { return (b + 0.5) * c + 0.5 * (HitGrid::kTile - 1) * c; }
inline double tile_spread(double c) { return 0.5 * (HitGrid::kTile - 1) * c * std::sqrt(2.0); }

}  // namespace

void field_force(const HitGrid& grid, double x, double y, double psi, double gx, double gy,
                 const FieldSettings& s, double* fx, double* fy) {
  double ax = 0.0, ay = 0.0;
  const double dgx = gx - x, dgy = gy - y, dg = std::hypot(dgx, dgy);
  if (dg > 0.0) {
    ax = s.goal_intensity * dgx / dg;
    ay = s.goal_intensity * dgy / dg;
  }
  const double c = grid.cell_m();
  const double hx = std::cos(psi), hy = std::sin(psi);
  const double cos_cone = std::cos(s.half_angle_rad), r2 = s.radius_m * s.radius_m;
  double ox = 0.0, oy = 0.0;
  // A tile none of whose cell centres can lie within the radius and the cone ahead is skipped:
  // its centre is too far, or off the cone by more than the angle its half-diagonal subtends.
  // The cells visited, and the order of the sums, are those of a walk over every tile.
  const double spread = tile_spread(c);
  auto may_push = [&](std::int64_t bx, std::int64_t by) {
    const double dx = tile_centre(bx, c) - x, dy = tile_centre(by, c) - y, d = std::hypot(dx, dy);
    if (d > s.radius_m + spread + 1e-9) return false;
    if (d <= spread) return true;
    const double off = std::acos(std::clamp((dx * hx + dy * hy) / d, -1.0, 1.0));
    return off <= s.half_angle_rad + std::asin(spread / d) + 1e-9;
  };
  grid.for_each_hit_until(s.threshold, cell_floor(x - s.radius_m, c), cell_floor(y - s.radius_m, c),
                          cell_floor(x + s.radius_m, c), cell_floor(y + s.radius_m, c), may_push,
                          [&](std::int64_t ix, std::int64_t iy, std::uint16_t h) {
                            const double dx = (ix + 0.5) * c - x, dy = (iy + 0.5) * c - y;
                            const double d2 = dx * dx + dy * dy;
                            if (d2 > r2 || d2 == 0.0) return true;
                            const double d = std::sqrt(d2);
                            if ((dx * hx + dy * hy) < cos_cone * d) return true;  // outside the cone ahead
                            const double w = std::min(static_cast<double>(h), s.hit_cap) * c / d2;
                            ox -= w * dx;
                            oy -= w * dy;
                            return true;
                          });
  *fx = ax + s.obstacle_intensity * ox;
  *fy = ay + s.obstacle_intensity * oy;
}

FieldPath field_path(const HitGrid& grid, double x, double y, double psi, double v0, double gx,
                     double gy, const FieldSettings& s) {
  if (!(s.dt_s > 0) || !(s.mass_kg > 0) || !(s.min_turn_radius_m > 0) || !(s.max_speed_mps > 0))
    throw std::invalid_argument("field path needs positive dt, mass, turning radius and speed limit");
  FieldPath p;
  double v = std::clamp(v0, 0.0, s.max_speed_mps);
  auto record = [&] {
    p.xs.push_back(x);
    p.ys.push_back(y);
    p.psis.push_back(psi);
    p.speeds.push_back(v);
  };
  record();
  for (int k = 0; k < s.max_steps; ++k) {
    if (std::hypot(gx - x, gy - y) <= s.goal_tolerance_m) {
      p.reached = true;
      break;
    }
    double fx, fy;
    field_force(grid, x, y, psi, gx, gy, s, &fx, &fy);
    const double hx = std::cos(psi), hy = std::sin(psi);
    const double at = (fx * hx + fy * hy) / s.mass_kg, an = (-fx * hy + fy * hx) / s.mass_kg;
    // The turn rate never exceeds speed / minimum radius: a particle at rest cannot turn
    // (the planner turns the vehicle in hover instead).
    v = std::clamp(v + at * s.dt_s, 0.0, s.max_speed_mps);
    const double rate = v > 0.0 ? std::clamp(an / v, -v / s.min_turn_radius_m, v / s.min_turn_radius_m) : 0.0;
    psi = std::remainder(psi + rate * s.dt_s, 2.0 * M_PI);
    x += v * std::cos(psi) * s.dt_s;
    y += v * std::sin(psi) * s.dt_s;
    record();
    if (v == 0.0 && at <= 0.0) break;  // stalled: the force holds the particle back
  }
  return p;
}

bool segment_clear(const HitGrid& grid, double x0, double y0, double x1, double y1, double radius_m,
                   std::uint16_t threshold) {
  const double c = grid.cell_m();
  const double ex = x1 - x0, ey = y1 - y0, len2 = ex * ex + ey * ey;
  // The distance from (px, py), relative to (x0, y0), to the segment.
  auto distance = [&](double px, double py) {
    const double t = len2 > 0 ? std::clamp((px * ex + py * ey) / len2, 0.0, 1.0) : 0.0;
    return std::hypot(px - t * ex, py - t * ey);
  };
  // A tile holds a cell centre within radius_m of the segment only if its own centre lies within
  // radius_m and the half-diagonal of its cell centres: the other tiles of the box are skipped.
  const double reach = radius_m + tile_spread(c);
  auto near = [&](std::int64_t bx, std::int64_t by) {
    return distance(tile_centre(bx, c) - x0, tile_centre(by, c) - y0) <= reach + 1e-9;
  };
  return grid.for_each_hit_until(threshold, cell_floor(std::min(x0, x1) - radius_m, c), cell_floor(std::min(y0, y1) - radius_m, c),
                                 cell_floor(std::max(x0, x1) + radius_m, c), cell_floor(std::max(y0, y1) + radius_m, c), near,
                                 [&](std::int64_t ix, std::int64_t iy, std::uint16_t) {
                                   return !(distance((ix + 0.5) * c - x0, (iy + 0.5) * c - y0) < radius_m);  // false: touched
                                 });
}

}  // namespace rotornav
