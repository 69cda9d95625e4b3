#include "rotornav/raycast.hpp"

#include "rotornav/ray.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rotornav {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Ray o + t d against segment a + s (b - a): t >= 0 and s in [0, 1], else +inf.
// Parallel rays (including a ray running along a wall) report no hit. s gets a tolerance
// of 1e-9 of the segment's length so that a ray through a vertex shared by two walls
// cannot slip between them by rounding.
inline double ray_segment(double ox, double oy, double dx, double dy, const Segment& g) {
  const double ex = g.bx - g.ax, ey = g.by - g.ay;
  const double denom = dx * ey - dy * ex;
  if (denom == 0.0) return kInf;
  const double wx = g.ax - ox, wy = g.ay - oy;
  const double t = (wx * ey - wy * ex) / denom;
  const double s = (wx * dy - wy * dx) / denom;
  if (t < 0.0 || s < -1e-9 || s > 1.0 + 1e-9) return kInf;
  return t;
}

inline double point_segment(double x, double y, const Segment& g) {
  const double ex = g.bx - g.ax, ey = g.by - g.ay;
  const double len2 = ex * ex + ey * ey;
  double s = 0.0;
  if (len2 > 0.0) s = std::clamp(((x - g.ax) * ex + (y - g.ay) * ey) / len2, 0.0, 1.0);
  const double px = g.ax + s * ex - x, py = g.ay + s * ey - y;
  return std::sqrt(px * px + py * py);
}

// Liang-Barsky: does segment g touch the box [x0, x1] x [y0, y1]?
bool segment_touches_box(const Segment& g, double x0, double y0, double x1, double y1) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = g.bx - g.ax, dy = g.by - g.ay;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {g.ax - x0, x1 - g.ax, g.ay - y0, y1 - g.ay};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
    } else {
      const double r = q[i] / p[i];
      if (p[i] < 0.0) t0 = std::max(t0, r);
      else t1 = std::min(t1, r);
      if (t0 > t1) return false;
    }
  }
  return true;
}

}  // namespace

SegmentIndex::SegmentIndex(std::vector<Segment> segments, double cell_m)
    : segments_(std::move(segments)) {
  for (const auto& g : segments_) {
    if (!std::isfinite(g.ax) || !std::isfinite(g.ay) || !std::isfinite(g.bx) || !std::isfinite(g.by))
      throw std::invalid_argument("segment coordinates must be finite");
  }
  if (segments_.empty()) {
    start_.assign(2, 0);
    return;
  }
  double xmin = kInf, ymin = kInf, xmax = -kInf, ymax = -kInf;
  for (const auto& g : segments_) {
    xmin = std::min({xmin, g.ax, g.bx});
    xmax = std::max({xmax, g.ax, g.bx});
    ymin = std::min({ymin, g.ay, g.by});
    ymax = std::max({ymax, g.ay, g.by});
  }
  const double pad = 1e-6 * std::max({1.0, xmax - xmin, ymax - ymin});
  xmin -= pad; ymin -= pad; xmax += pad; ymax += pad;
  const double w = xmax - xmin, h = ymax - ymin;
  if (cell_m <= 0.0) {
    // About one segment per cell on average: short rays test few walls, long walls span cells.
    cell_m = std::sqrt(w * h / static_cast<double>(segments_.size()));
  }
  // Bound the index to 4M cells so a huge sparse map cannot exhaust memory.
  cell_m = std::max({cell_m, std::sqrt(w * h / 4.0e6), 1e-3});
  cell_ = cell_m;
  x0_ = xmin;
  y0_ = ymin;
  nx_ = std::max(1, static_cast<int>(std::ceil(w / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(h / cell_)));

  const std::size_t ncell = static_cast<std::size_t>(nx_) * ny_;
  std::vector<std::uint32_t> count(ncell + 1, 0);
  const double eps = 1e-9 * std::max(1.0, cell_);
  auto for_cells = [&](const Segment& g, auto&& fn) {
    const int i0 = std::clamp(static_cast<int>(std::floor((std::min(g.ax, g.bx) - x0_) / cell_)), 0, nx_ - 1);
    const int i1 = std::clamp(static_cast<int>(std::floor((std::max(g.ax, g.bx) - x0_) / cell_)), 0, nx_ - 1);
    const int j0 = std::clamp(static_cast<int>(std::floor((std::min(g.ay, g.by) - y0_) / cell_)), 0, ny_ - 1);
    const int j1 = std::clamp(static_cast<int>(std::floor((std::max(g.ay, g.by) - y0_) / cell_)), 0, ny_ - 1);
    for (int j = std::max(0, j0 - 1); j <= std::min(ny_ - 1, j1 + 1); ++j)
      for (int i = std::max(0, i0 - 1); i <= std::min(nx_ - 1, i1 + 1); ++i) {
        const double bx0 = x0_ + i * cell_ - eps, by0 = y0_ + j * cell_ - eps;
        if (segment_touches_box(g, bx0, by0, bx0 + cell_ + 2 * eps, by0 + cell_ + 2 * eps))
          fn(static_cast<std::size_t>(j) * nx_ + i);
      }
  };
  for (const auto& g : segments_) for_cells(g, [&](std::size_t c) { ++count[c + 1]; });
  for (std::size_t c = 0; c < ncell; ++c) count[c + 1] += count[c];
  start_ = count;
  ids_.resize(start_[ncell]);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::uint32_t k = 0; k < segments_.size(); ++k)
    for_cells(segments_[k], [&](std::size_t c) { ids_[fill[c]++] = k; });
}

double SegmentIndex::cast(double ox, double oy, double dx, double dy, double max_range_m) const {
  if (segments_.empty() || !(max_range_m > 0.0)) return kInf;
  // Clip the ray [0, max_range] to the index box (slab method).
  double t0 = 0.0, t1 = max_range_m;
  if (!clip_ray_to_box(ox, oy, dx, dy, x0_, y0_, max_x(), max_y(), t0, t1)) return kInf;

  // Walk the cells the ray crosses (Amanatides-Woo) and stop once the nearest hit so far
  // lies inside the cell just searched: no later cell can hold a nearer one.
  const double px = ox + dx * t0, py = oy + dy * t0;
  int ix = std::clamp(static_cast<int>(std::floor((px - x0_) / cell_)), 0, nx_ - 1);
  int iy = std::clamp(static_cast<int>(std::floor((py - y0_) / cell_)), 0, ny_ - 1);
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double tdx = dx != 0.0 ? cell_ / std::abs(dx) : kInf;
  const double tdy = dy != 0.0 ? cell_ / std::abs(dy) : kInf;
  double tmx = dx > 0 ? (x0_ + (ix + 1) * cell_ - ox) / dx : dx < 0 ? (x0_ + ix * cell_ - ox) / dx : kInf;
  double tmy = dy > 0 ? (y0_ + (iy + 1) * cell_ - oy) / dy : dy < 0 ? (y0_ + iy * cell_ - oy) / dy : kInf;
  double best = kInf;
  while (true) {
    const std::size_t c = static_cast<std::size_t>(iy) * nx_ + ix;
    for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k)
      best = std::min(best, ray_segment(ox, oy, dx, dy, segments_[ids_[k]]));
    const double t_exit = std::min(tmx, tmy);
    if (best <= t_exit || t_exit > t1) break;
    if (tmx < tmy) {
      ix += sx;
      tmx += tdx;
      if (ix < 0 || ix >= nx_) break;
    } else {
      iy += sy;
      tmy += tdy;
      if (iy < 0 || iy >= ny_) break;
    }
  }
  return best <= max_range_m ? best : kInf;
}

void SegmentIndex::cast_many(double ox, double oy, const double* angles_rad, std::size_t n,
                             double max_range_m, double* out_m) const {
  for (std::size_t i = 0; i < n; ++i)
    out_m[i] = cast(ox, oy, std::cos(angles_rad[i]), std::sin(angles_rad[i]), max_range_m);
}

double SegmentIndex::nearest_distance(double x, double y, double limit_m) const {
  if (segments_.empty()) return kInf;
  double best = kInf;
  if (!std::isfinite(limit_m)) {
    for (const auto& g : segments_) best = std::min(best, point_segment(x, y, g));
    return best;
  }
  const double r = std::max(limit_m, 0.0);
  const int i0 = static_cast<int>(std::floor((x - r - x0_) / cell_));
  const int i1 = static_cast<int>(std::floor((x + r - x0_) / cell_));
  const int j0 = static_cast<int>(std::floor((y - r - y0_) / cell_));
  const int j1 = static_cast<int>(std::floor((y + r - y0_) / cell_));
  for (int j = std::max(0, j0); j <= std::min(ny_ - 1, j1); ++j)
    for (int i = std::max(0, i0); i <= std::min(nx_ - 1, i1); ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * nx_ + i;
      for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k)
        best = std::min(best, point_segment(x, y, segments_[ids_[k]]));
    }
  return best < r ? best : kInf;
}

void rasterize_segments(const std::vector<Segment>& segments, double x0, double y0, double res,
                        int rows, int cols, std::uint8_t* out) {
  if (!(res > 0.0)) throw std::invalid_argument("raster resolution must be positive");
  auto mark_row = [&](int r, double u0, double u1) {
    if (r < 0 || r >= rows) return;
    if (u0 > u1) std::swap(u0, u1);
    const int c0 = std::max(0, static_cast<int>(std::floor(u0)));
    const int c1 = std::min(cols - 1, static_cast<int>(std::floor(u1)));
    for (int c = c0; c <= c1; ++c) out[static_cast<std::size_t>(r) * cols + c] = 1;
  };
  for (const auto& g : segments) {
    // In pixel units: u along columns, v along rows.
    const double ua = (g.ax - x0) / res, va = (g.ay - y0) / res;
    const double ub = (g.bx - x0) / res, vb = (g.by - y0) / res;
    const double vmin = std::min(va, vb), vmax = std::max(va, vb);
    const int r0 = static_cast<int>(std::floor(vmin)), r1 = static_cast<int>(std::floor(vmax));
    if (r1 < 0 || r0 >= rows) continue;
    if (va == vb) {
      mark_row(r0, ua, ub);
      continue;
    }
    // Each pixel row the segment crosses: the columns between its entry and exit.
    for (int r = std::max(r0, 0); r <= std::min(r1, rows - 1); ++r) {
      const double v0 = std::max(static_cast<double>(r), vmin);
      const double v1 = std::min(static_cast<double>(r + 1), vmax);
      const double s0 = (v0 - va) / (vb - va), s1 = (v1 - va) / (vb - va);
      mark_row(r, ua + s0 * (ub - ua), ua + s1 * (ub - ua));
    }
  }
}

}  // namespace rotornav
