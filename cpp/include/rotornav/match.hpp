// The paper's scan matcher (Algorithm 1): a real scan against virtual scans of the hit grid,
// searched by an adaptive pattern search, with an optional correlative coarse start.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "rotornav/grid.hpp"

namespace rotornav {

// Every value comes from the caller (rotornav's Python settings): the zeros are no defaults.
struct MatchSettings {
  // Adaptive direct search over the shift (dx, dy, dpsi) of the true pose in the guess frame.
  double step_xy_m = 0;  // first step in x and y
  double step_psi_rad = 0;  // first step in heading
  double max_step_xy_m = 0;  // a step grows on success up to this
  double max_step_psi_rad = 0;
  double tol_xy_m = 0;  // the search ends when every step is below its tolerance
  double tol_psi_rad = 0;
  double grow = 0;  // step factor after a successful move
  double shrink = 0;  // step factor after a failed one
  int max_evaluations = 0;  // per search pass
  // Filters and norm of step 7 and 8.
  double sigma_m = 0;  // expected range error, one sigma: a constant part ...
  double sigma_rel = 0;  // ... plus this fraction of the range; errors are scored in sigmas
  double gate = 0;  // errors beyond this many sigmas count as this (outliers, occlusions)
  double jump_m = 0;  // no interpolation across a virtual-scan jump larger than this
  int norm = 0;  // 1: mean absolute error, 2: mean squared error
  int first_stride = 0;  // the first pass uses (and casts) every k-th beam, each re-cast halves k
  int min_points = 0;  // fewer common points: no match
  // Virtual scans.
  std::uint16_t threshold = 0;  // hits that make a cell an obstacle
  double virtual_window_m = 0;  // > 0: hit-weighted mean depth over this window past the first cell
  double virtual_window_rel = 0;  // ... plus this fraction of the range
  int virtual_recentre = 0;  // mean-shift steps of that window (HitGrid::virtual_scan)
  double max_range_m = 0;  // virtual rays end here
  int recasts = 0;  // re-cast at the improved estimate and search again (0: Algorithm 1)
  double recast_xy_m = 0;  // ... unless the last pass moved less than this
  double recast_psi_rad = 0;  // ... and turned less than this
  // Correlative coarse start, for large initial errors; disabled when coarse_xy_m <= 0.
  double coarse_xy_m = 0;  // half-width of the translation window
  double coarse_psi_rad = 0;  // half-width of the heading window
  double coarse_res_psi_rad = 0;  // heading step; the translation step is the field's cell
  double coarse_max_range_m = 0;  // beams beyond this are not used in the coarse start
  int coarse_stride = 0;  // every k-th beam in the coarse start
  int coarse_candidates = 0;  // the search refines this many distinct best coarse poses
  double coarse_retry_error = 0;  // > 0, without a prior: when the best refined pose ends above this error over every valid point, ...
  int coarse_retry_candidates = 0;  // ... the search also refines the next best coarse poses, up to this many in all
  double coarse_prior_xy = 0;  // the coarse score loses this per m^2 of distance from the guess ...
  double coarse_prior_psi = 0;  // ... and this per rad^2 of turn from it (0: no prior)
  double refine_radius_xy_m = 0;  // > 0: the search from a coarse pose stays this close to it ...
  double refine_radius_psi_rad = 0;  // ... and turns at most this from it
  double coarse_skip_error = 0;  // > 0: search from the guess first; below this error, no coarse start ...
  double coarse_if_moved_m = 0;  // ... unless it moved farther than this from the guess (0: no such check)
  // A prior on the guess: the objective gains d' A d for a position d (m, global frame) away
  // from the guess, A = [[prior_xx, prior_xy], [prior_xy, prior_yy]] (per m^2, positive
  // semi-definite; all 0: none). Where the scan cannot tell positions apart (along an aisle)
  // the guess decides.
  double prior_xx = 0, prior_xy = 0, prior_yy = 0;
  // With a prior and profile_half_m > 0: the scan objective is also taken at profile_steps
  // positions within +- profile_half_m of the estimate along the direction its Hessian is
  // weakest in, and exp(-profile_points * (f - f_min)) weighs them: the mean and variance
  // of that likelihood say where along an aisle the scan alone puts the pose, and how sure
  // it is, where the objective has more than one minimum there.
  double profile_half_m = 0;
  int profile_steps = 0;
  double profile_points = 0;
  bool has_prior() const { return prior_xx != 0.0 || prior_xy != 0.0 || prior_yy != 0.0; }
  double prior(double dx, double dy) const { return prior_xx * dx * dx + 2.0 * prior_xy * dx * dy + prior_yy * dy * dy; }
};

// A blurred occupancy of the grid at a coarse cell (exp(-d^2 / 2 cell^2) of the distance d
// to the nearest obstacle cell, within two cells) over a square around a centre, clipped to
// the grid's extent: the score of the correlative coarse start. With it, max-pooled copies
// of the field (level h: the largest value in each 2^h x 2^h block of cells), the bounds of
// the branch and bound. Rebuilt when the map has grown or the guess has left it (settings).
class LikelihoodField {
 public:
  // Builds the field over centre +- reach_m (clipped to the grid's extent) with cells of
  // about res_m (a whole multiple of the grid cell), from grid cells at or over threshold,
  // and its pooled levels 1..levels.
  void build(const HitGrid& grid, double cx, double cy, double reach_m, double res_m,
             std::uint16_t threshold, int levels = 0);
  bool empty() const { return nx_ == 0 || ny_ == 0; }
  double res_m() const { return res_; }
  double center_x() const { return cx_; }
  double center_y() const { return cy_; }
  double reach_m() const { return reach_; }
  // Field value at cell (i, j) of the field (0 outside it).
  float at(int i, int j) const {
    return (i >= 0 && j >= 0 && i < nx_ && j < ny_) ? v_[static_cast<std::size_t>(j) * nx_ + i] : 0.0f;
  }
  int levels() const { return static_cast<int>(pooled_.size()); }
  // Level l's values as one row-major array of nx x ny cells whose first is field cell
  // (-pad, -pad): pooled(l, i, j) is v[(j + pad) * nx + i + pad] inside it, 0 outside. For loops
  // over many points at one level (the coarse start's bounds), which then skip pooled's branches.
  struct Level {
    const float* v;
    int nx, ny, pad;
  };
  Level level(int l) const {
    if (l == 0) return {v_.data(), nx_, ny_, 0};
    const int pad = (1 << l) - 1;
    return {pooled_[l - 1].data(), nx_ + pad, ny_ + pad, pad};
  }
  // Largest field value over the cells (i..i+2^level-1, j..j+2^level-1); level 0 is at().
  float pooled(int l, int i, int j) const {
    const Level L = level(l);
    i += L.pad;
    j += L.pad;
    return (i >= 0 && j >= 0 && i < L.nx && j < L.ny) ? L.v[static_cast<std::size_t>(j) * L.nx + i] : 0.0f;
  }
  // Cell indices of point (x, y).
  int col(double x) const { return static_cast<int>(std::floor(x / res_) - x0_); }
  int row(double y) const { return static_cast<int>(std::floor(y / res_) - y0_); }

 private:
  double res_ = 0, cx_ = 0, cy_ = 0, reach_ = 0;
  std::int64_t x0_ = 0, y0_ = 0;  // coarse cell index of the square's corner
  int nx_ = 0, ny_ = 0;  // cells: the square clipped to the grid's extent
  std::vector<float> v_;
  std::vector<std::vector<float>> pooled_;  // levels 1.., each padded by 2^level - 1 cells below
  std::vector<std::uint8_t> occ_;  // scratch of build: the coarsened grid ...
  std::vector<float> rows_;        // ... and a level pooled along rows only
};

struct MatchResult {
  double x = 0, y = 0, psi = 0;  // estimated pose, global frame
  double error = 0;  // the objective at the estimate: mean truncated error, in sigmas
  double inlier_rms_m = 0;  // RMS range error of the points within the gate, m
  double inlier_error = 0;  // mean error of the points within the gate, in sigmas
  int points = 0;  // common points used at the estimate
  int inliers = 0;  // of which within the gate
  int valid_points = 0;  // valid beams in the real scan
  int iterations = 0;  // objective evaluations, all passes
  int passes = 0;  // search passes (1 + re-casts done)
  double coarse_score = -1;       // fraction of likelihood of the coarse start (-1: not run)
  // With a prior: the objective's own Hessian in x and y at the estimate (global frame, per
  // m^2; central differences over 10 cm steps, the final pass's virtual scan), beside the
  // prior's 2 * [[prior_xx, prior_xy], [prior_xy, prior_yy]]: how much of the estimate's pull
  // from the guess the scan made. NaN without a prior.
  double hxx = NAN, hxy = NAN, hyy = NAN;
  // With a profile (MatchSettings::profile_half_m): its unit direction (global frame), the
  // likelihood's mean offset along it from the estimate (m) and its variance (m^2). NaN without.
  double profile_wx = NAN, profile_wy = NAN, profile_mean_m = NAN, profile_var_m2 = NAN;
};

// Matches a scan (beam i at angle_min + i * increment in the sensor frame) against the grid,
// starting from the guessed pose (gx, gy, gpsi). The coarse start runs when its window is
// set and a non-empty field is given.
MatchResult match_scan(const HitGrid& grid, const LikelihoodField* field, const double* ranges,
                       std::size_t n, double angle_min, double increment, double range_min,
                       double range_max, double gx, double gy, double gpsi, const MatchSettings& s);

}  // namespace rotornav
