#include "rotornav/neighbourhood.hpp"

#include <algorithm>
#include <cmath>

namespace rotornav {

namespace {

constexpr int kMaxHalfBeams = 32;  // a neighbourhood spans at most this many beams either side
constexpr double kMinReturns = 5;  // fewer returns give no scatter worth reading
constexpr double kPi = 3.14159265358979323846;

struct AxisTable {
  double c[256], s[256];
  AxisTable() {
    for (int q = 0; q < 256; ++q) {
      const double a = (q - 0.5) / 255.0 * kPi;
      c[q] = std::cos(a), s[q] = std::sin(a);
    }
  }
};
const AxisTable kAxes;

}  // namespace

std::vector<Neighbourhood> scan_neighbourhoods(double psi, double angle_min, double increment, const double* ranges,
                                               std::size_t n, double range_min, double range_max, double noise_m,
                                               double noise_rel, double window_m) {
  auto valid = [&](std::size_t i) { return std::isfinite(ranges[i]) && ranges[i] >= range_min && ranges[i] <= range_max; };
  // Running sums over the beams (points relative to the sensor) make each neighbourhood's
  // mean and scatter a difference of two entries: c[k] sums beams 0..k-1.
  struct Sums {
    double n = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0, nxx = 0, nxy = 0, nyy = 0;
  };
  std::vector<Sums> c(n + 1);
  std::vector<Neighbourhood> out(n);
  std::vector<std::size_t> run(n);  // the first beam of the run of joined returns that beam i ends
  for (std::size_t i = 0; i < n; ++i) {
    Sums s = c[i];
    if (valid(i)) {
      const double a = psi + angle_min + static_cast<double>(i) * increment, r = ranges[i];
      const double ex = std::cos(a), ey = std::sin(a), sg = noise_m + noise_rel * r, s2 = sg * sg;
      const double px = r * ex, py = r * ey;
      out[i].ex = ex, out[i].ey = ey, out[i].px = px, out[i].py = py;
      s.n += 1, s.x += px, s.y += py;
      s.xx += px * px, s.xy += px * py, s.yy += py * py;
      s.nxx += s2 * ex * ex, s.nxy += s2 * ex * ey, s.nyy += s2 * ey * ey;
    }
    c[i + 1] = s;
    // Consecutive returns lie on one surface unless their ranges part by more than 5 cm and
    // 5 sigmas: a window that takes in a door's jamb and the wall behind it spoils the
    // blocks it enters (with 10 % of the range instead of 7.5 %, the RMS error of twenty
    // simulated flights was 1.09 and 1.12 times larger with two layouts of the fits).
    const double sigma = noise_m + noise_rel * std::max(ranges[i], i > 0 ? ranges[i - 1] : 0.0);
    const bool joined = i > 0 && valid(i) && valid(i - 1) && std::abs(ranges[i] - ranges[i - 1]) <= 0.05 + 5.0 * sigma;
    run[i] = joined ? run[i - 1] : i;
  }
  std::vector<std::size_t> run_end(n);
  for (std::size_t i = n; i-- > 0;) run_end[i] = (i + 1 < n && run[i + 1] == run[i]) ? run_end[i + 1] : i;
  const double da = std::abs(increment);
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid(i)) continue;
    const auto half = static_cast<std::size_t>(std::clamp(static_cast<int>(std::ceil(0.5 * window_m / (ranges[i] * da))), 2, kMaxHalfBeams));
    const std::size_t lo = std::max(run[i], i >= half ? i - half : 0), hi = std::min(run_end[i], i + half);
    const Sums& a = c[lo];
    const Sums& b = c[hi + 1];
    const double N = b.n - a.n;
    out[i].n = N;
    if (N < kMinReturns) continue;
    const double mx = (b.x - a.x) / N, my = (b.y - a.y) / N;
    // The scatter about the mean, less what the range noise alone gives it: E[scatter] =
    // (true scatter) + (N - 1) / N * sum of sigma^2 e e' for independent noise along each beam.
    const double k = (N - 1.0) / N;
    out[i].cxx = (b.xx - a.xx) - N * mx * mx - k * (b.nxx - a.nxx);
    out[i].cxy = (b.xy - a.xy) - N * mx * my - k * (b.nxy - a.nxy);
    out[i].cyy = (b.yy - a.yy) - N * my * my - k * (b.nyy - a.nyy);
  }
  return out;
}

bool scatter_normal(double txx, double txy, double tyy, double& nx, double& ny, double& ratio) {
  const double h = 0.5 * (txx - tyy), root = std::sqrt(h * h + txy * txy), mid = 0.5 * (txx + tyy);
  const double l1 = mid + root, l2 = mid - root;
  if (!(l1 > 0.0)) return false;
  ratio = std::max(0.0, l2) / l1;
  // The eigenvector of the smaller eigenvalue: (txy, l2 - txx) or (l2 - tyy, txy), whichever
  // is the longer (the other can vanish).
  double ex = l2 - tyy, ey = txy;
  if (txx > tyy) ex = txy, ey = l2 - txx;
  const double norm = std::sqrt(ex * ex + ey * ey);  // not hypot: a scatter's entries are far from overflow
  if (norm > 0.0) {
    nx = ex / norm, ny = ey / norm;
  } else {  // an axis-aligned scatter
    nx = txx >= tyy ? 0.0 : 1.0, ny = txx >= tyy ? 1.0 : 0.0;
  }
  return true;
}

void facing_normal(const Neighbourhood& h, double ex, double ey, double& fx, double& fy) {
  double ratio = 1.0;
  if (!(h.n >= kMinReturns && scatter_normal(h.cxx, h.cxy, h.cyy, fx, fy, ratio))) fx = -ex, fy = -ey;
  if (fx * ex + fy * ey > 0.0) fx = -fx, fy = -fy;
}

std::uint8_t axis_code(double fx, double fy) {
  double a = std::atan2(fy, fx);
  if (a < 0.0) a += kPi;
  if (a >= kPi) a -= kPi;
  return static_cast<std::uint8_t>(1 + std::min(254, static_cast<int>(a / kPi * 255.0)));
}

void axis_of(std::uint8_t code, double& ax, double& ay) { ax = kAxes.c[code], ay = kAxes.s[code]; }

}  // namespace rotornav
