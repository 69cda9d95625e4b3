#include "surface.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rotornav {

namespace {

constexpr int kMaxHalfBeams = 32;  // a neighbourhood spans at most this many beams either side

}  // namespace

SurfaceMap::SurfaceMap(double block_m, double noise_m, double noise_rel, double window_m)
    : noise_m_(noise_m), noise_rel_(noise_rel), window_m_(window_m) {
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
  auto valid = [&](std::size_t i) { return std::isfinite(ranges[i]) && ranges[i] >= range_min && ranges[i] <= range_max; };
  // Running sums over the beams (points relative to the sensor) make each neighbourhood's
  // mean and scatter a difference of two entries: c[k] sums beams 0..k-1.
  struct Sums {
    double n = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0, nxx = 0, nxy = 0, nyy = 0;
  };
  std::vector<Sums> c(n + 1);
  std::vector<double> px(n), py(n);
  std::vector<std::size_t> run(n);  // the first beam of the run of joined returns that beam i ends
  for (std::size_t i = 0; i < n; ++i) {
    Sums s = c[i];
    if (valid(i)) {
      const double a = psi + angle_min + static_cast<double>(i) * increment, r = ranges[i];
      const double ex = std::cos(a), ey = std::sin(a), sg = noise_m_ + noise_rel_ * r, s2 = sg * sg;
      px[i] = r * ex, py[i] = r * ey;
      s.n += 1, s.x += px[i], s.y += py[i];
      s.xx += px[i] * px[i], s.xy += px[i] * py[i], s.yy += py[i] * py[i];
      s.nxx += s2 * ex * ex, s.nxy += s2 * ex * ey, s.nyy += s2 * ey * ey;
    }
    c[i + 1] = s;
    // Consecutive returns lie on one surface unless their ranges part by more than 5 cm and
    // 5 sigmas: a window that takes in a door's jamb and the wall behind it spoils the
    // blocks it enters (with 10 % of the range instead of 7.5 %, the RMS error of twenty
    // simulated flights was 1.09 and 1.12 times larger with two layouts of the fits).
    const double sigma = noise_m_ + noise_rel_ * std::max(ranges[i], i > 0 ? ranges[i - 1] : 0.0);
    const bool joined = i > 0 && valid(i) && valid(i - 1) && std::abs(ranges[i] - ranges[i - 1]) <= 0.05 + 5.0 * sigma;
    run[i] = joined ? run[i - 1] : i;
  }
  std::vector<std::size_t> run_end(n);
  for (std::size_t i = n; i-- > 0;) run_end[i] = (i + 1 < n && run[i + 1] == run[i]) ? run_end[i + 1] : i;
  const double da = std::abs(increment);
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid(i)) continue;
    const auto half = static_cast<std::size_t>(std::clamp(static_cast<int>(std::ceil(0.5 * window_m_ / (ranges[i] * da))), 2, kMaxHalfBeams));
    const std::size_t lo = std::max(run[i], i >= half ? i - half : 0), hi = std::min(run_end[i], i + half);
    const Sums& a = c[lo];
    const Sums& b = c[hi + 1];
    const double N = b.n - a.n;
    if (N < 5) continue;
    const double mx = (b.x - a.x) / N, my = (b.y - a.y) / N;
    // The scatter about the mean, less what the range noise alone gives it: E[scatter] =
    // (true scatter) + (N - 1) / N * sum of sigma^2 e e' for independent noise along each beam.
    const double k = (N - 1.0) / N;
    const double cxx = (b.xx - a.xx) - N * mx * mx - k * (b.nxx - a.nxx);
    const double cxy = (b.xy - a.xy) - N * mx * my - k * (b.nxy - a.nxy);
    const double cyy = (b.yy - a.yy) - N * my * my - k * (b.nyy - a.nyy);
    const double gx = x + px[i], gy = y + py[i];
    for (Level& level : levels_) {
      const double side = level.block_m();
      const std::int64_t bx = static_cast<std::int64_t>(std::floor(gx / side));
      const std::int64_t by = static_cast<std::int64_t>(std::floor(gy / side));
      Block& blk = level.block_for_write(bx, by);
      blk.n += 1.0;
      blk.sx += gx - static_cast<double>(bx) * side;
      blk.sy += gy - static_cast<double>(by) * side;
      blk.txx += cxx / N, blk.txy += cxy / N, blk.tyy += cyy / N;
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
  return fit_window(window_of(qx, qy, radius_m));
}

SurfaceFit SurfaceMap::fit_window(const Window& w) const {
  SurfaceFit f;
  const Level& level = levels_[static_cast<std::size_t>(w.level)];
  const double block_ = level.block_m();
  const std::int64_t bx0 = w.bx - w.k, bx1 = w.bx + w.k, by0 = w.by - w.k, by1 = w.by + w.k;
  // Offsets from the window's first block keep the sums small and exact.
  double n = 0, sx = 0, sy = 0, txx = 0, txy = 0, tyy = 0;
  for (std::int64_t by = by0; by <= by1; ++by) {
    const double oy = static_cast<double>(by - by0) * block_;
    level.for_row(by, bx0, bx1, [&](std::int64_t bx, const Block& b) {
      if (b.n == 0.0) return;
      n += b.n;
      sx += b.sx + static_cast<double>(bx - bx0) * block_ * b.n;
      sy += b.sy + oy * b.n;
      txx += b.txx, txy += b.txy, tyy += b.tyy;
    });
  }
  f.hits = n;
  if (n <= 0.0) return f;
  f.mx = static_cast<double>(bx0) * block_ + sx / n;
  f.my = static_cast<double>(by0) * block_ + sy / n;
  const double h = 0.5 * (txx - tyy), root = std::sqrt(h * h + txy * txy), mid = 0.5 * (txx + tyy);
  const double l1 = mid + root, l2 = mid - root;
  if (!(l1 > 0.0)) return f;
  f.ratio = std::max(0.0, l2) / l1;
  // The normal is the eigenvector of the smaller eigenvalue: (txy, l2 - txx) or (l2 - tyy, txy),
  // whichever is the longer (the other can vanish).
  double nx = l2 - tyy, ny = txy;
  if (txx > tyy) nx = txy, ny = l2 - txx;
  const double norm = std::hypot(nx, ny);
  if (norm > 0.0) {
    f.nx = nx / norm, f.ny = ny / norm;
  } else {  // an axis-aligned scatter
    f.nx = txx >= tyy ? 0.0 : 1.0, f.ny = txx >= tyy ? 1.0 : 0.0;
  }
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
  SurfaceFit last_fit;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = ranges[i];
    if (!std::isfinite(r) || r < range_min || r > range_max) continue;
    const double a = psi + angle_min + static_cast<double>(i) * increment;
    const double ex = std::cos(a), ey = std::sin(a);
    const double s = sigma_m + sigma_rel * r;
    // Consecutive beams often end in one block: their fit is the same.
    const Window w = window_of(x + r * ex, y + r * ey, std::max(radius_min_m, radius_sigmas * s));
    if (!(w == last_window)) last_fit = fit_window(w), last_window = w;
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
