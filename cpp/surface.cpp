#include "rotornav/surface.hpp"

#include "rotornav/neighbourhood.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rotornav {

namespace {

constexpr double kSectorRad = 2.0 * 3.14159265358979323846 / 180.0;  // a sided fit is reused within this step of direction

}  // namespace

SurfaceMap::SurfaceMap(double block_m, double noise_m, double noise_rel, double window_m, bool sided)
    : noise_m_(noise_m), noise_rel_(noise_rel), window_m_(window_m), sided_(sided) {
  if (!(block_m > 0.0) || !std::isfinite(block_m)) throw std::invalid_argument("surface block must be a positive number of metres");
  if (!(noise_m >= 0.0) || !(noise_rel >= 0.0) || !(window_m > 0.0))
    throw std::invalid_argument("surface noise must be >= 0 and the window > 0");
  for (int l = 0; l < kLevels; ++l) levels_.emplace_back(block_m * std::pow(kLevelFactor, l));
}

SurfaceMap::Level::Level(const Level& o)
    : block_(o.block_), tx0_(o.tx0_), ty0_(o.ty0_), tnx_(o.tnx_), tny_(o.tny_), tiles_(o.tiles_.size()) {
  for (std::size_t k = 0; k < tiles_.size(); ++k)
    if (o.tiles_[k]) tiles_[k] = std::make_unique<Tile>(*o.tiles_[k]);
}

SurfaceMap::Level& SurfaceMap::Level::operator=(const Level& o) {
  if (this != &o) *this = Level(o);
  return *this;
}

void SurfaceMap::Level::grow_to(std::int64_t tx, std::int64_t ty) { grow_tile_table(tiles_, tx0_, ty0_, tnx_, tny_, tx, ty); }

SurfaceMap::Block& SurfaceMap::Level::block_for_write(std::int64_t bx, std::int64_t by) {
  const std::int64_t tx = floor_div(bx, kSide), ty = floor_div(by, kSide);
  if (tnx_ == 0 || tx < tx0_ || ty < ty0_ || tx >= tx0_ + tnx_ || ty >= ty0_ + tny_) grow_to(tx, ty);
  auto& slot = tiles_[static_cast<std::size_t>((ty - ty0_) * tnx_ + (tx - tx0_))];
  if (!slot) slot = std::make_unique<Tile>();
  return slot->b[(by - ty * kSide) * kSide + (bx - tx * kSide)];
}

void SurfaceMap::integrate(double x, double y, double psi, double angle_min, double increment,
                           const double* ranges, std::size_t n, double range_min, double range_max) {
  const std::vector<Neighbourhood> hoods =
      scan_neighbourhoods(psi, angle_min, increment, ranges, n, range_min, range_max, noise_m_, noise_rel_, window_m_);
  for (std::size_t i = 0; i < n; ++i) {
    const Neighbourhood& h = hoods[i];
    if (h.n < 5) continue;  // invalid beams too
    const double gx = x + h.px, gy = y + h.py;
    double fx = 0.0, fy = 0.0;
    if (sided_) facing_normal(h, h.ex, h.ey, fx, fy);
    for (Level& level : levels_) {
      const double side = level.block_m();
      const std::int64_t bx = static_cast<std::int64_t>(std::floor(gx / side));
      const std::int64_t by = static_cast<std::int64_t>(std::floor(gy / side));
      Block& blk = level.block_for_write(bx, by);
      if (sided_ && blk.axis == 0) blk.axis = axis_code(fx, fy);
      Sums& sums = blk.side[sided_ ? side_of(blk.axis, fx, fy) : 0];
      sums.n += 1.0;
      sums.sx += gx - static_cast<double>(bx) * side;
      sums.sy += gy - static_cast<double>(by) * side;
      sums.txx += h.cxx / h.n, sums.txy += h.cxy / h.n, sums.tyy += h.cyy / h.n;
    }
  }
}

SurfaceMap::Window SurfaceMap::window_of(double qx, double qy, double radius_m) const {
  // The finest level on which a window of about 2 radius_m spans at most kMaxSpan blocks.
  Window w;
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    const double side = levels_[l].block_m();
    w.level = static_cast<int>(l);
    w.k = std::max<std::int64_t>(1, std::llround(radius_m / side - 0.5));
    if (2 * w.k + 1 <= kMaxSpan) break;
  }
  w.k = std::min<std::int64_t>(w.k, (kMaxSpan - 1) / 2);
  const double side = levels_[static_cast<std::size_t>(w.level)].block_m();
  w.bx = static_cast<std::int64_t>(std::floor(qx / side));
  w.by = static_cast<std::int64_t>(std::floor(qy / side));
  return w;
}

SurfaceFit SurfaceMap::fit(double qx, double qy, double radius_m) const {
  return fit_window(window_of(qx, qy, radius_m), 0.0, 0.0);
}

SurfaceFit SurfaceMap::fit_window(const Window& w, double dx, double dy) const {
  SurfaceFit f;
  const Level& level = levels_[static_cast<std::size_t>(w.level)];
  const double block_ = level.block_m();
  const std::int64_t bx0 = w.bx - w.k, bx1 = w.bx + w.k, by0 = w.by - w.k, by1 = w.by + w.k;
  // Offsets from the window's first block keep the sums small and exact. Sides: each block's
  // ray side from its mean normal (both sides' scatter), and both sides too, for a window
  // that holds none of the side the ray meets.
  const bool by_side = sided_ && (dx != 0.0 || dy != 0.0);
  double n = 0, sx = 0, sy = 0, txx = 0, txy = 0, tyy = 0;
  double an = 0, asx = 0, asy = 0, atxx = 0, atxy = 0, atyy = 0;
  for (std::int64_t by = by0; by <= by1; ++by) {
    const double oy = static_cast<double>(by - by0) * block_;
    level.for_row(by, bx0, bx1, [&](std::int64_t bx, const Block& b) {
      Sums both = b.side[0];
      both.add(b.side[1]);
      if (both.n == 0.0) return;
      const double ox = static_cast<double>(bx - bx0) * block_;
      if (by_side) {
        an += both.n, asx += both.sx + ox * both.n, asy += both.sy + oy * both.n;
        atxx += both.txx, atxy += both.txy, atyy += both.tyy;
      }
      const Sums* s = &both;
      if (by_side) {
        double ux = 0.0, uy = 0.0, ratio = 1.0;
        // A block whose scatter reads no direction takes the ray's side about its first axis.
        if (!scatter_normal(both.txx, both.txy, both.tyy, ux, uy, ratio)) axis_of(b.axis, ux, uy);
        s = &b.side[ray_side(b.axis, ux, uy, dx, dy)];
        if (s->n == 0.0) return;
      }
      n += s->n;
      sx += s->sx + ox * s->n;
      sy += s->sy + oy * s->n;
      txx += s->txx, txy += s->txy, tyy += s->tyy;
    });
  }
  if (by_side && n == 0.0) n = an, sx = asx, sy = asy, txx = atxx, txy = atxy, tyy = atyy;
  f.hits = n;
  if (n <= 0.0) return f;
  f.mx = static_cast<double>(bx0) * block_ + sx / n;
  f.my = static_cast<double>(by0) * block_ + sy / n;
  scatter_normal(txx, txy, tyy, f.nx, f.ny, f.ratio);  // leaves the defaults (no surface) without a direction
  return f;
}

HeadingRefinement SurfaceMap::refine_heading(double x, double y, double psi, double angle_min, double increment,
                                             const double* ranges, std::size_t n, double range_min, double range_max,
                                             double sigma_m, double sigma_rel, double surface_sigma_m, double gate,
                                             int steps, double radius_min_m, double radius_sigmas, double max_ratio,
                                             double min_hits, int min_points) const {
  HeadingRefinement out{psi, 0};
  struct Pair {
    double px, py, mx, my, nx, ny, w;  // the point from the sensor at psi, its surface's point and normal, 1 / sigma^2
  };
  std::vector<Pair> pairs;
  pairs.reserve(n);
  Window last_window{-1, 0, 0, 0};
  long last_sector = 0;
  SurfaceFit last_fit;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = ranges[i];
    if (!std::isfinite(r) || r < range_min || r > range_max) continue;
    const double a = psi + angle_min + static_cast<double>(i) * increment;
    const double ex = std::cos(a), ey = std::sin(a);
    const double s = sigma_m + sigma_rel * r;
    // Consecutive beams often end in one block: their fit is the same (on a sided map, while
    // the beam's direction stays within one 2 deg step: the sides it meets change only where
    // it grazes a block's surface).
    const Window w = window_of(x + r * ex, y + r * ey, std::max(radius_min_m, radius_sigmas * s));
    const long sector = sided_ ? std::lround(std::floor(a / kSectorRad)) : 0;
    if (!(w == last_window) || sector != last_sector) last_fit = fit_window(w, ex, ey), last_window = w, last_sector = sector;
    const SurfaceFit& f = last_fit;
    if (f.hits < min_hits || f.ratio > max_ratio) continue;
    const double along_normal = s * (f.nx * ex + f.ny * ey);
    pairs.push_back({r * ex, r * ey, f.mx, f.my, f.nx, f.ny, 1.0 / (along_normal * along_normal + surface_sigma_m * surface_sigma_m)});
  }
  if (static_cast<int>(pairs.size()) < min_points) return out;
  double turn = 0.0;  // from psi
  for (int it = 0; it < steps; ++it) {
    const double c = std::cos(turn), sn = std::sin(turn);
    double g = 0, h = 0;
    int used = 0;
    for (const Pair& q : pairs) {
      const double dx = c * q.px - sn * q.py, dy = sn * q.px + c * q.py;  // the point from the sensor
      const double d = q.nx * (x + dx - q.mx) + q.ny * (y + dy - q.my);
      if (d * d * q.w > gate * gate) continue;
      const double j = q.nx * (-dy) + q.ny * dx;  // d(d)/d(psi)
      g += q.w * j * d, h += q.w * j * j;
      ++used;
    }
    out.points = used;
    if (used < min_points || !(h > 0.0)) return HeadingRefinement{psi, used};
    turn -= g / h;
  }
  const double p = psi + turn;
  out.psi = p;
  return out;
}

}  // namespace rotornav
