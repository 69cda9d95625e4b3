#include "rotornav/match.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace rotornav {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Point {
  double x, y;  // sensor frame, m
};

struct Objective {
  double value = kInf;  // mean truncated norm over the common points
  int points = 0;
  int inliers = 0;
  double inlier_sq = 0.0;  // sum of squared inlier range errors, m^2
  double inlier_u = 0.0;   // sum of inlier errors in sigmas
};

// atan2 to 2e-4 rad (a 7th-order polynomial on [0, 1]; largest near the diagonals), a third
// of the cost of std::atan2. That is 5 % of a 0.25 deg beam spacing, but it swings with the
// bearing and averages out over a scan: against maps built at the true poses of the office
// lap, matches leaned -0.008 deg with it and -0.006 deg with an atan good to 1e-8 rad
// (noiseless scans: +0.0085 and +0.0081), within their standard errors of 0.002.
// Written with selects, not branches, so that a loop over points vectorises.
inline double fast_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double mx = std::max(ax, ay), mn = std::min(ax, ay);
  const double a = mn / (mx == 0.0 ? 1.0 : mx), s = a * a;  // (0, 0) gives 0
  double r = ((-0.0464964749 * s + 0.15931422) * s - 0.327622764) * s * a + a;
  r = ay > ax ? 1.57079637 - r : r;
  r = x < 0 ? 3.14159274 - r : r;
  return y < 0 ? -r : r;
}

// Steps 6 to 8 of Algorithm 1 for one candidate shift: roto-translate the real points into
// the guess frame, look up the virtual scan at each point's bearing, and average the
// truncated range error over the points both scans cover. The work runs in passes over
// the points, so that the geometry and the divisions run without branches (and vectorise),
// and only the look-up branches; the sums keep the points' order.
class ShiftObjective {
 public:
  ShiftObjective(const std::vector<Point>& pts, const std::vector<double>& virt, double angle_min,
                 double increment, const MatchSettings& s, std::size_t stride)
      : pts_(pts), virt_(virt), a0_(angle_min), s_(s), stride_(stride),
        inv_inc_(1.0 / increment), m_((pts.size() + stride - 1) / stride), r_(m_), f_(m_), e_(m_), d_(m_) {}

  Objective operator()(double dx, double dy, double dpsi) const {
    const double c = std::cos(dpsi), sn = std::sin(dpsi);
    const double n_last = static_cast<double>(virt_.size() - 1);
    const Point* pts = pts_.data();
    double* r = r_.data();
    double* f = f_.data();
    // Each point's range and fractional beam index in the guess scan.
    for (std::size_t k = 0; k < m_; ++k) {
      const Point& p = pts[k * stride_];
      const double x = c * p.x - sn * p.y + dx, y = sn * p.x + c * p.y + dy;
      r[k] = std::sqrt(x * x + y * y);
      f[k] = (fast_atan2(y, x) - a0_) * inv_inc_;
    }
    // The virtual range there; the points both scans cover keep their error and its scale.
    const double* virt = virt_.data();
    const std::size_t last = virt_.size() - 1;
    const double jump_m = s_.jump_m, sigma_m = s_.sigma_m, sigma_rel = s_.sigma_rel;
    double* e = e_.data();
    double* d = d_.data();
    std::size_t n = 0;
    for (std::size_t k = 0; k < m_; ++k) {
      const double fk = f[k];
      const bool in_view = fk >= 0.0 && fk <= n_last;  // inside the virtual field of view
      const std::size_t i0 = in_view ? static_cast<std::size_t>(fk) : 0;
      const std::size_t i1 = std::min(i0 + 1, last);
      const double w = fk - static_cast<double>(i0);
      const double v0 = virt[i0], v1 = virt[i1];
      // Interpolate across a smooth surface, else take the nearer beam. An infinite (no map)
      // neighbour makes the difference inf or NaN, so the test fails, as it should.
      const bool smooth = std::abs(v0 - v1) < jump_m;
      const double v = smooth ? v0 + w * (v1 - v0) : (w < 0.5 ? v0 : v1);
      // Kept only where the map shows something: the points common to both scans. Written
      // always and counted when kept, which needs no branch.
      e[n] = std::abs(r[k] - v);
      d[n] = sigma_m + sigma_rel * r[k];
      n += in_view && std::isfinite(v);
    }
    // Errors in sigmas of the range noise.
    double* u = r;  // the ranges are no longer needed
    for (std::size_t k = 0; k < n; ++k) u[k] = e[k] / d[k];
    Objective o;
    const double gate = s_.gate;
    const bool squared = s_.norm == 2;
    double sum = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double t = std::min(u[k], gate);
      sum += squared ? t * t : t;
      const bool inlier = u[k] < gate;
      o.inliers += inlier;
      o.inlier_sq += inlier ? e[k] * e[k] : 0.0;
      o.inlier_u += inlier ? u[k] : 0.0;
    }
    o.points = static_cast<int>(n);
    if (o.points * static_cast<int>(stride_) >= s_.min_points) o.value = sum / o.points;
    return o;
  }

 private:
  const std::vector<Point>& pts_;
  const std::vector<double>& virt_;
  double a0_;
  const MatchSettings& s_;
  std::size_t stride_;
  double inv_inc_;
  std::size_t m_;  // points used: every stride-th
  mutable std::vector<double> r_, f_, e_, d_;  // per-point scratch of one evaluation
};

// Adaptive direct search: each axis tries a step either way; success moves and grows the
// step, failure shrinks it; the search ends when every step is below its tolerance. It
// minimises the objective plus the prior; best keeps the objective alone.
struct SearchResult {
  double shift[3] = {0, 0, 0};
  Objective best;
  int evaluations = 0;
};

// Where a refinement searches: the region it may search, within r_xy_m and r_psi_rad of the
// pose it started from (the coarse start's lattice pose), and the prior that pulls it
// towards the guess, both checked for a shift of the current pass's pose.
struct TrustRegion {
  double x0, y0, psi0;  // where the refinement started
  double gx, gy;        // the guess, for the prior
  const MatchSettings& s;
  double r_xy_m = 0.0, r_psi_rad = 0.0;  // 0: unbounded
  double px = 0, py = 0, ppsi = 0, c = 1, sn = 0;  // the current pass's pose (the shifts' frame)
  void set_pass(double x, double y, double psi) {
    px = x, py = y, ppsi = psi, c = std::cos(psi), sn = std::sin(psi);
  }
  void global(const double shift[3], double& x, double& y) const {
    x = px + c * shift[0] - sn * shift[1];
    y = py + sn * shift[0] + c * shift[1];
  }
  bool allows(const double shift[3]) const {
    if (r_xy_m <= 0.0 && r_psi_rad <= 0.0) return true;
    double x, y;
    global(shift, x, y);
    return (r_xy_m <= 0.0 || std::hypot(x - x0, y - y0) <= r_xy_m) &&
           (r_psi_rad <= 0.0 || std::abs(std::remainder(ppsi + shift[2] - psi0, 2 * M_PI)) <= r_psi_rad);
  }
  double prior(const double shift[3]) const {
    if (!s.has_prior()) return 0.0;
    double x, y;
    global(shift, x, y);
    return s.prior(x - gx, y - gy);
  }
};

SearchResult pattern_search(const ShiftObjective& f, const double first_step[3], const MatchSettings& s,
                            const TrustRegion& region) {
  SearchResult r;
  r.best = f(0, 0, 0);
  r.evaluations = 1;
  if (!std::isfinite(r.best.value)) return r;
  double total = r.best.value + region.prior(r.shift);
  double h[3] = {first_step[0], first_step[1], first_step[2]};
  const double tol[3] = {s.tol_xy_m, s.tol_xy_m, s.tol_psi_rad};
  const double hmax[3] = {s.max_step_xy_m, s.max_step_xy_m, s.max_step_psi_rad};
  while (r.evaluations < s.max_evaluations) {
    bool active = false;
    for (int k = 0; k < 3 && r.evaluations < s.max_evaluations; ++k) {
      if (h[k] < tol[k]) continue;
      active = true;
      bool moved = false;
      for (int sign : {1, -1}) {
        double c[3] = {r.shift[0], r.shift[1], r.shift[2]};
        c[k] += sign * h[k];
        if (!region.allows(c)) continue;  // outside the trust region: a failed move
        const Objective o = f(c[0], c[1], c[2]);
        ++r.evaluations;
        const double with_prior = o.value + region.prior(c);
        if (with_prior < total) {
          total = with_prior;
          r.best = o;
          std::copy(c, c + 3, r.shift);
          h[k] = std::min(h[k] * s.grow, hmax[k]);
          moved = true;
          break;
        }
      }
      if (!moved) h[k] *= s.shrink;
    }
    if (!active) break;
  }
  return r;
}

// Compose pose (x, y, psi) with a shift given in its own frame.
void compose(double& x, double& y, double& psi, const double shift[3]) {
  const double c = std::cos(psi), sn = std::sin(psi);
  x += c * shift[0] - sn * shift[1];
  y += sn * shift[0] + c * shift[1];
  psi = std::remainder(psi + shift[2], 2.0 * M_PI);
}

struct Candidate {
  double score, x, y, psi;
};

// Correlative search: the best poses of a lattice around the guess (every heading step
// within the window, every field cell of translation), scored by the mean likelihood of the
// scan's points less the motion prior, found by branch and bound: a block of 2^h x 2^h
// translations is bounded by the pooled field of level h, and is split only while its bound
// beats the poses kept. The result equals scoring every lattice pose (tested). Returns the
// best `keep_poses` poses, best first, each at least 2.5 lattice steps (in translation or heading)
// from the ones before it.
std::vector<Candidate> coarse_start(const LikelihoodField& field, const std::vector<Point>& pts, double gx,
                                    double gy, double gpsi, const MatchSettings& s, int keep_poses) {
  const double res = field.res_m();
  std::vector<Point> use;
  for (std::size_t i = 0; i < pts.size(); i += static_cast<std::size_t>(std::max(1, s.coarse_stride))) {
    if (std::hypot(pts[i].x, pts[i].y) <= s.coarse_max_range_m) use.push_back(pts[i]);
  }
  if (use.empty()) return {};
  const int w = static_cast<int>(std::ceil(s.coarse_xy_m / res));
  const int nrot = static_cast<int>(std::ceil(s.coarse_psi_rad / s.coarse_res_psi_rad));
  int top = 0;
  while ((1 << top) < 2 * w + 1) ++top;
  top = std::min(top, field.levels());  // with too few levels, the top blocks are searched whole
  const std::size_t keep = static_cast<std::size_t>(std::max(1, keep_poses));
  const double inv_n = 1.0 / static_cast<double>(use.size());
  std::vector<Candidate> best;  // sorted by score, best first
  auto distinct = [&](const Candidate& a, const Candidate& b) {
    return std::hypot(a.x - b.x, a.y - b.y) > 2.5 * res ||
           std::abs(std::remainder(a.psi - b.psi, 2 * M_PI)) > 2.5 * s.coarse_res_psi_rad;
  };
  auto floor_score = [&]() { return best.size() == keep ? best.back().score : -kInf; };
  auto offer = [&](const Candidate& c) {
    if (c.score <= floor_score() + 1e-9) return;
    for (std::size_t i = 0; i < best.size(); ++i) {
      if (!distinct(c, best[i])) {
        if (c.score <= best[i].score + 1e-9) return;  // a better neighbour is kept already
        best.erase(best.begin() + static_cast<std::ptrdiff_t>(i));
        break;
      }
    }
    best.insert(std::upper_bound(best.begin(), best.end(), c,
                                 [](const Candidate& a, const Candidate& b) { return a.score > b.score; }),
                c);
    if (best.size() > keep) best.pop_back();
  };
  // The prior's least cost over offsets lo..hi (cells) on one axis.
  auto near_sq = [&](int lo, int hi) {
    const int d = lo > 0 ? lo : (hi < 0 ? -hi : 0);
    return (d * res) * (d * res);
  };
  struct Node {
    int k, level, di, dj;  // heading step, block level, offsets of its lowest corner
    double bound;
  };
  std::vector<std::vector<int>> ci(2 * nrot + 1, std::vector<int>(use.size())), cj = ci;
  auto bound = [&](const Node& nd) {
    const std::vector<int>& I = ci[nd.k + nrot];
    const std::vector<int>& J = cj[nd.k + nrot];
    const LikelihoodField::Level L = field.level(nd.level);
    const int di = nd.di + L.pad, dj = nd.dj + L.pad;
    double sum = 0.0;  // field.pooled(nd.level, I[p] + nd.di, J[p] + nd.dj) summed, the level's branches hoisted
    for (std::size_t p = 0; p < use.size(); ++p) {
      const int i = I[p] + di, j = J[p] + dj;
      sum += (i >= 0 && j >= 0 && i < L.nx && j < L.ny) ? L.v[static_cast<std::size_t>(j) * L.nx + i] : 0.0f;
    }
    const int hi = (1 << nd.level) - 1;
    const double dpsi = nd.k * s.coarse_res_psi_rad;
    return sum * inv_n - s.coarse_prior_xy * (near_sq(nd.di, std::min(nd.di + hi, w)) + near_sq(nd.dj, std::min(nd.dj + hi, w))) -
           s.coarse_prior_psi * dpsi * dpsi;
  };
  // The roots: for every heading, blocks of the top level tiling the window.
  std::vector<Node> roots;
  for (int k = -nrot; k <= nrot; ++k) {
    const double psi = gpsi + k * s.coarse_res_psi_rad;
    const double c = std::cos(psi), sn = std::sin(psi);
    for (std::size_t p = 0; p < use.size(); ++p) {
      ci[k + nrot][p] = field.col(gx + c * use[p].x - sn * use[p].y);
      cj[k + nrot][p] = field.row(gy + sn * use[p].x + c * use[p].y);
    }
    for (int dj = -w; dj <= w; dj += 1 << top)
      for (int di = -w; di <= w; di += 1 << top) {
        Node nd{k, top, di, dj, 0.0};
        nd.bound = bound(nd);
        roots.push_back(nd);
      }
  }
  std::sort(roots.begin(), roots.end(), [](const Node& a, const Node& b) { return a.bound > b.bound; });
  std::vector<Node> stack;
  for (const Node& root : roots) {
    if (root.bound <= floor_score() + 1e-9) break;  // sorted: no later root can do better
    stack.assign(1, root);
    while (!stack.empty()) {
      const Node nd = stack.back();
      stack.pop_back();
      if (nd.bound <= floor_score() + 1e-9) continue;
      if (nd.level == 0) {  // a lattice pose: its bound is its score
        offer({nd.bound, gx + nd.di * res, gy + nd.dj * res, std::remainder(gpsi + nd.k * s.coarse_res_psi_rad, 2 * M_PI)});
        continue;
      }
      const int half = 1 << (nd.level - 1);
      Node kids[4];
      int n = 0;
      for (int b = 0; b < 4; ++b) {
        Node kid{nd.k, nd.level - 1, nd.di + (b & 1) * half, nd.dj + (b >> 1) * half, 0.0};
        if (kid.di > w || kid.dj > w) continue;
        kid.bound = bound(kid);
        // Kept in ascending bound, ties in order of creation (an insertion sort: what
        // std::sort does for so few, without GCC's false out-of-bounds warning).
        int at = n++;
        for (; at > 0 && kid.bound < kids[at - 1].bound; --at) kids[at] = kids[at - 1];
        kids[at] = kid;
      }
      for (int b = 0; b < n; ++b) stack.push_back(kids[b]);  // best on top: searched first
    }
  }
  return best;
}

// The scan's beams: their bearings in the sensor frame, and those bearings' unit vectors,
// so that each re-cast turns them by the pose's heading instead of calling cos and sin.
struct Beams {
  std::size_t n;
  double angle_min, increment;  // rad
  std::vector<double> cos, sin;
  Beams(std::size_t n_, double angle_min_, double increment_)
      : n(n_), angle_min(angle_min_), increment(increment_), cos(n_), sin(n_) {
    for (std::size_t i = 0; i < n; ++i) {
      const double a = angle_min + static_cast<double>(i) * increment;
      cos[i] = std::cos(a);
      sin[i] = std::sin(a);
    }
  }
};

// The objective's Hessian in global x and y at `shift` of a pass whose pose has heading psi,
// by central differences over kHessianStep; into out.hxx, hxy, hyy. The step spans a wall's
// noisy band, so it measures the basin, not the bumps within it: at 2 cm the cells' stair-
// steps along a warehouse aisle read as 0.8 cm of along-track precision, where the scan
// alone was 17 cm off (RMS); at 10 cm the aisle's curvature is a tenth of that.
constexpr double kHessianStep = 0.1;  // m
void scan_hessian(const ShiftObjective& f, const double shift[3], double psi, MatchResult& out) {
  const double c = std::cos(psi), sn = std::sin(psi), h = kHessianStep;
  auto at = [&](double gx, double gy) {  // a global step, turned into the pass's frame
    return f(shift[0] + c * gx + sn * gy, shift[1] - sn * gx + c * gy, shift[2]).value;
  };
  const double f0 = at(0, 0);
  out.hxx = (at(h, 0) - 2 * f0 + at(-h, 0)) / (h * h);
  out.hyy = (at(0, h) - 2 * f0 + at(0, -h)) / (h * h);
  out.hxy = (at(h, h) - at(h, -h) - at(-h, h) + at(-h, -h)) / (4 * h * h);
}

// The likelihood profile of the objective along the Hessian's weakest direction (see
// MatchSettings::profile_half_m), at the final pass's virtual scan and the estimate's
// heading; into out.profile_*. The objective here is the scan's alone (no prior), so the
// profile says where the scan puts the pose, not where the prior held it.
void scan_profile(const ShiftObjective& f, const double shift[3], double psi, const MatchSettings& s, MatchResult& out) {
  if (!std::isfinite(out.hxx + out.hxy + out.hyy) || s.profile_steps < 2) return;
  // The eigenvector of the smaller eigenvalue of [[hxx, hxy], [hxy, hyy]].
  const double a = out.hxx, b = out.hxy, d = out.hyy;
  const double lo = 0.5 * (a + d) - std::sqrt(0.25 * (a - d) * (a - d) + b * b);
  double wx = b, wy = lo - a;
  if (std::hypot(wx, wy) < 1e-12) wx = lo - d, wy = b;
  if (std::hypot(wx, wy) < 1e-12) wx = 1.0, wy = 0.0;
  const double norm = std::hypot(wx, wy);
  wx /= norm, wy /= norm;
  const double c = std::cos(psi), sn = std::sin(psi);
  const int k_n = s.profile_steps;
  std::vector<double> off(k_n), val(k_n);
  double f_min = kInf;
  for (int k = 0; k < k_n; ++k) {
    off[k] = -s.profile_half_m + 2.0 * s.profile_half_m * k / (k_n - 1);
    const double gx = off[k] * wx, gy = off[k] * wy;
    val[k] = f(shift[0] + c * gx + sn * gy, shift[1] - sn * gx + c * gy, shift[2]).value;
    if (std::isfinite(val[k])) f_min = std::min(f_min, val[k]);
  }
  if (!std::isfinite(f_min)) return;
  double sw = 0.0, swd = 0.0, swdd = 0.0;
  for (int k = 0; k < k_n; ++k) {
    if (!std::isfinite(val[k])) continue;
    const double w = std::exp(-s.profile_points * (val[k] - f_min));
    sw += w, swd += w * off[k], swdd += w * off[k] * off[k];
  }
  const double mean = swd / sw, step = 2.0 * s.profile_half_m / (k_n - 1);
  out.profile_wx = wx, out.profile_wy = wy, out.profile_mean_m = mean;
  // Plus a uniform spread over one step: the lattice cannot tell positions within a step apart.
  out.profile_var_m2 = std::max(swdd / sw - mean * mean, 0.0) + step * step / 12.0;
}

// The pattern search with its re-casts from one start pose (steps 3 to 10 of Algorithm 1).
MatchResult refine(const HitGrid& grid, const std::vector<Point>& pts, const Beams& beams, double x, double y,
                   double psi, const MatchSettings& s, bool bounded, double gx, double gy) {
  const std::size_t n = beams.n;
  const double angle_min = beams.angle_min, increment = beams.increment;
  MatchResult out;
  TrustRegion region{x, y, psi, gx, gy, s};
  if (bounded) region.r_xy_m = s.refine_radius_xy_m, region.r_psi_rad = s.refine_radius_psi_rad;
  std::vector<double> virt;
  virt.reserve(n);
  double step[3] = {s.step_xy_m, s.step_xy_m, s.step_psi_rad};
  for (int pass = 0; pass <= s.recasts; ++pass) {
    const std::size_t stride = pass == s.recasts ? 1 : static_cast<std::size_t>(std::max(1, s.first_stride >> pass));
    // Step 3: the virtual scan at the current estimate, at every stride-th of the real
    // scan's bearings: a pass over every stride-th point needs no finer one.
    const double c = std::cos(psi), sn = std::sin(psi);
    virt.clear();
    for (std::size_t i = 0; i < n; i += stride)
      virt.push_back(grid.cast_one(x, y, c * beams.cos[i] - sn * beams.sin[i], sn * beams.cos[i] + c * beams.sin[i],
                                   s.max_range_m, s.threshold, s.virtual_window_m, s.virtual_window_rel, s.virtual_recentre));
    // Steps 5 to 10: search the shift.
    const ShiftObjective f(pts, virt, angle_min, increment * static_cast<double>(stride), s, stride);
    region.set_pass(x, y, psi);
    const SearchResult r = pattern_search(f, step, s, region);
    // A pass that barely moved needs no re-cast (below).
    const bool barely_moved = std::hypot(r.shift[0], r.shift[1]) < s.recast_xy_m && std::abs(r.shift[2]) < s.recast_psi_rad;
    // After the last pass, with a prior: the scan's own curvature.
    if ((pass == s.recasts || barely_moved) && s.has_prior() && std::isfinite(r.best.value)) {
      scan_hessian(f, r.shift, psi, out);
      if (s.profile_half_m > 0.0) scan_profile(f, r.shift, psi, s, out);
    }
    out.iterations += r.evaluations;
    out.passes = pass + 1;
    out.error = r.best.value;
    out.points = r.best.points;
    out.inliers = r.best.inliers;
    out.inlier_rms_m = r.best.inliers > 0 ? std::sqrt(r.best.inlier_sq / r.best.inliers) : kInf;
    out.inlier_error = r.best.inliers > 0 ? r.best.inlier_u / r.best.inliers : kInf;
    if (!std::isfinite(r.best.value)) break;
    compose(x, y, psi, r.shift);
    if (barely_moved) break;  // later passes start from small steps
    step[0] = step[1] = std::max(s.tol_xy_m * 8, std::min(s.step_xy_m, 0.25 * std::hypot(r.shift[0], r.shift[1]) + s.tol_xy_m * 8));
    step[2] = std::max(s.tol_psi_rad * 8, std::min(s.step_psi_rad, 0.25 * std::abs(r.shift[2]) + s.tol_psi_rad * 8));
  }
  out.x = x;
  out.y = y;
  out.psi = psi;
  return out;
}

// The error of a match over every valid point of the scan, those the map does not cover
// counted as outliers: the pose that explains more of the scan wins. Used to choose between
// the searches from the guess and from the coarse poses, since the objective itself (the
// mean over the covered points) can fall by covering fewer.
double covered_error(const MatchResult& r, std::size_t valid, const MatchSettings& s) {
  if (!std::isfinite(r.error) || valid == 0) return kInf;
  const double outlier = s.norm == 2 ? s.gate * s.gate : s.gate;
  const double uncovered = static_cast<double>(valid) - static_cast<double>(r.points);
  return (r.error * r.points + outlier * std::max(0.0, uncovered)) / static_cast<double>(valid);
}

}  // namespace

void LikelihoodField::build(const HitGrid& grid, double cx, double cy, double reach_m, double res_m,
                            std::uint16_t threshold, int levels) {
  const int factor = std::max(1, static_cast<int>(std::lround(res_m / grid.cell_m())));
  res_ = factor * grid.cell_m();
  cx_ = cx;
  cy_ = cy;
  reach_ = reach_m;
  std::int64_t ex0, ey0, ex1, ey1;  // the grid's extent, in fine cells
  grid.extent(ex0, ey0, ex1, ey1);
  auto floor_div = [](std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
  x0_ = std::max(static_cast<std::int64_t>(std::floor((cx - reach_m) / res_)), floor_div(ex0, factor));
  y0_ = std::max(static_cast<std::int64_t>(std::floor((cy - reach_m) / res_)), floor_div(ey0, factor));
  const std::int64_t x1 = std::min(static_cast<std::int64_t>(std::floor((cx + reach_m) / res_)) + 1, floor_div(ex1 + factor - 1, factor));
  const std::int64_t y1 = std::min(static_cast<std::int64_t>(std::floor((cy + reach_m) / res_)) + 1, floor_div(ey1 + factor - 1, factor));
  nx_ = static_cast<int>(std::max<std::int64_t>(0, x1 - x0_));
  ny_ = static_cast<int>(std::max<std::int64_t>(0, y1 - y0_));
  if (empty()) {
    v_.clear();
    pooled_.clear();
    return;
  }
  constexpr int kBlur = 2;  // kernel radius in cells
  float kernel[2 * kBlur + 1][2 * kBlur + 1];
  for (int j = -kBlur; j <= kBlur; ++j)
    for (int i = -kBlur; i <= kBlur; ++i) kernel[j + kBlur][i + kBlur] = static_cast<float>(std::exp(-0.5 * (i * i + j * j)));
  // The buffers keep their memory between builds: a fresh one costs its page faults.
  occ_.assign(static_cast<std::size_t>(nx_) * ny_, 0);
  grid.coarsen(factor, threshold, x0_, y0_, nx_, ny_, occ_.data(), 1, true);  // the matcher's view of the map
  v_.assign(static_cast<std::size_t>(nx_) * ny_, 0.0f);
  for (int cyi = 0; cyi < ny_; ++cyi)
    for (int cxi = 0; cxi < nx_; ++cxi) {
      if (!occ_[static_cast<std::size_t>(cyi) * nx_ + cxi]) continue;
      for (int j = std::max(-kBlur, -cyi); j <= std::min(kBlur, ny_ - 1 - cyi); ++j)
        for (int i = std::max(-kBlur, -cxi); i <= std::min(kBlur, nx_ - 1 - cxi); ++i) {
          float& f = v_[static_cast<std::size_t>(cyi + j) * nx_ + cxi + i];
          f = std::max(f, kernel[j + kBlur][i + kBlur]);
        }
    }
  // Level h from level h-1: the largest of the four blocks of half the size it covers. In
  // the padded arrays (level h has 2^h - 1 cells of padding below) those four are the cells
  // (i - half, j - half), (i, j - half), (i - half, j) and (i, j) of level h-1, 0 outside it:
  // a maximum along rows, then along columns.
  pooled_.resize(static_cast<std::size_t>(std::max(levels, 0)));
  for (int h = 1; h <= levels; ++h) {
    const int half = 1 << (h - 1);
    const int pnx = nx_ + half - 1, pny = ny_ + half - 1;  // level h-1, padded
    const int nx = pnx + half, ny = pny + half;            // level h, padded
    const float* prev = h == 1 ? v_.data() : pooled_[h - 2].data();
    rows_.resize(static_cast<std::size_t>(nx) * pny);
    for (int j = 0; j < pny; ++j) {
      const float* in = prev + static_cast<std::size_t>(j) * pnx;
      float* out = rows_.data() + static_cast<std::size_t>(j) * nx;
      for (int i = 0; i < half; ++i) out[i] = in[i];
      for (int i = half; i < pnx; ++i) out[i] = std::max(in[i - half], in[i]);
      for (int i = pnx; i < nx; ++i) out[i] = in[i - half];
    }
    std::vector<float>& p = pooled_[h - 1];
    p.resize(static_cast<std::size_t>(nx) * ny);
    for (int j = 0; j < ny; ++j) {
      float* out = p.data() + static_cast<std::size_t>(j) * nx;
      const float* lo = j >= half ? rows_.data() + static_cast<std::size_t>(j - half) * nx : nullptr;
      const float* hi = j < pny ? rows_.data() + static_cast<std::size_t>(j) * nx : nullptr;
      if (lo && hi)
        for (int i = 0; i < nx; ++i) out[i] = std::max(lo[i], hi[i]);
      else
        std::copy(lo ? lo : hi, (lo ? lo : hi) + nx, out);
    }
  }
}

MatchResult match_scan(const HitGrid& grid, const LikelihoodField* field, const double* ranges,
                       std::size_t n, double angle_min, double increment, double range_min,
                       double range_max, double gx, double gy, double gpsi, const MatchSettings& s) {
  if (n < 2) throw std::invalid_argument("a scan needs at least two beams to match");
  if (s.threshold == 0) throw std::invalid_argument("match threshold must be at least 1 hit");
  // Step 2: the real scan's valid points, in the sensor frame.
  const Beams beams(n, angle_min, increment);
  std::vector<Point> pts;
  pts.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = ranges[i];
    if (!std::isfinite(r) || r < range_min || r > range_max) continue;
    pts.push_back({r * beams.cos[i], r * beams.sin[i]});
  }
  int iterations = 0;
  // A search from the guess first: when it ends with an error below coarse_skip_error the
  // guess was good, and the coarse start is not needed.
  MatchResult best;
  best.error = kInf;
  const bool coarse = (s.coarse_xy_m > 0.0 || s.coarse_psi_rad > 0.0) && field != nullptr && !field->empty();
  if (!coarse || s.coarse_skip_error > 0.0) {
    best = refine(grid, pts, beams, gx, gy, gpsi, s, false, gx, gy);
    iterations += best.iterations;
  }
  double coarse_score = -1.0;
  // A search from the guess that ended far from it is suspect: along a corridor its
  // objective falls by covering fewer points, and it can slide. The coarse start checks it.
  const bool slid = s.coarse_if_moved_m > 0.0 && std::isfinite(best.error) && std::hypot(best.x - gx, best.y - gy) > s.coarse_if_moved_m;
  if (coarse && (!(best.error < s.coarse_skip_error) || slid)) {
    // The coarse start's best poses; the one whose search ends lowest wins.
    const int first = std::max(1, s.coarse_candidates);
    std::vector<Candidate> starts = coarse_start(*field, pts, gx, gy, gpsi, s, first);
    if (!starts.empty()) coarse_score = starts.front().score;
    const MatchResult from_guess = best;  // error +inf when the search from the guess did not run
    for (std::size_t k = 0; k < starts.size(); ++k) {
      // The poses past the first few are tried only when the best so far fits poorly (its
      // error over every valid point, as the winner is chosen): a search from a far guess
      // can end in a wrong minimum while the right one is a runner-up of the coarse start.
      // They are found then, by a second coarse start that keeps more (the first ones are
      // the same: the coarse start is exact), so that a good match pays nothing for them.
      const Candidate c0 = starts[k];
      // A coarse pose within one lattice step of where the search from the guess ended
      // confirms it: a search from there would end in the same place.
      if (!(std::isfinite(from_guess.error) && std::hypot(c0.x - from_guess.x, c0.y - from_guess.y) <= field->res_m() &&
            std::abs(std::remainder(c0.psi - from_guess.psi, 2 * M_PI)) <= s.coarse_res_psi_rad)) {
        const MatchResult r = refine(grid, pts, beams, c0.x, c0.y, c0.psi, s, true, gx, gy);
        iterations += r.iterations;
        if (covered_error(r, pts.size(), s) + s.prior(r.x - gx, r.y - gy) <
            covered_error(best, pts.size(), s) + s.prior(best.x - gx, best.y - gy))
          best = r;
      }
      // Not with a prior: a predicted guess is near, and there a poor fit is mostly new ground
      // the map has not reached (a mission retried a quarter of its matches in offices, for no
      // gain, at 1.3 times the SLAM time).
      const bool poor = s.coarse_retry_error > 0.0 && !s.has_prior() &&
                        !(covered_error(best, pts.size(), s) <= s.coarse_retry_error);
      if (k + 1 == starts.size() && static_cast<int>(starts.size()) == first && poor && s.coarse_retry_candidates > first)
        starts = coarse_start(*field, pts, gx, gy, gpsi, s, s.coarse_retry_candidates);
      if (k + 1 >= static_cast<std::size_t>(first) && !poor) break;
    }
    if (starts.empty() && s.coarse_skip_error <= 0.0) {  // no coarse pose: the guess alone, once
      best = refine(grid, pts, beams, gx, gy, gpsi, s, false, gx, gy);
      iterations += best.iterations;
    }
  }
  best.iterations = iterations;
  best.valid_points = static_cast<int>(pts.size());
  best.coarse_score = coarse_score;
  return best;
}

}  // namespace rotornav
