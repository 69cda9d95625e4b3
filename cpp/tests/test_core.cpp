// Tests of the compiled core through the library a C++ program links (rotornav_core), against
// answers it does not produce itself: distances worked out by hand, A*'s optimal length on an
// open raster, and a scan match against the pose the scan was cast from. Plain CTest: the
// program's exit status is the verdict, each failed check prints a line.
#include <cmath>
#include <cstdio>
#include <vector>

#include "rotornav/astar.hpp"
#include "rotornav/grid.hpp"
#include "rotornav/match.hpp"
#include "rotornav/raycast.hpp"

namespace {

int failures = 0;

void check(bool ok, const char* what, double got, double want, double tol) {
  if (!ok) {
    std::printf("FAIL %s: got %.6g, want %.6g within %.3g\n", what, got, want, tol);
    ++failures;
  }
}

void near(const char* what, double got, double want, double tol) { check(std::fabs(got - want) <= tol, what, got, want, tol); }

// An 8 x 6 m room of four walls, its corner at the origin.
rotornav::SegmentIndex room() {
  return rotornav::SegmentIndex({{0, 0, 8, 0}, {8, 0, 8, 6}, {8, 6, 0, 6}, {0, 6, 0, 0}});
}

// A noiseless scan of n beams over 270 deg from (x, y, psi), as the laser would take it.
std::vector<double> scan(const rotornav::SegmentIndex& walls, double x, double y, double psi, int n,
                         double angle_min, double increment) {
  std::vector<double> angles(n), ranges(n);
  for (int i = 0; i < n; ++i) angles[i] = psi + angle_min + i * increment;
  walls.cast_many(x, y, angles.data(), n, 30.0, ranges.data());
  return ranges;
}

void test_ray_casts_meet_the_walls_where_geometry_puts_them() {
  auto walls = room();
  // From (2, 3): 6 m east to x = 8; at 45 deg the top wall 3 m up comes first, 3 sqrt 2 m away.
  near("cast east", walls.cast(2, 3, 1, 0, 30), 6.0, 1e-12);
  near("cast at 45 deg", walls.cast(2, 3, std::sqrt(0.5), std::sqrt(0.5), 30), 3 * std::sqrt(2.0), 1e-12);
  check(std::isinf(walls.cast(2, 3, 1, 0, 5.0)), "cast beyond max range is inf", walls.cast(2, 3, 1, 0, 5.0), INFINITY, 0);
  near("nearest wall", walls.nearest_distance(2, 3, 10), 2.0, 1e-12);
}

void test_astar_finds_the_octile_length_on_an_open_raster() {
  // 20 x 30 free cells, corner to corner: 19 diagonal steps and 10 straight ones.
  const int rows = 20, cols = 30;
  std::vector<std::uint8_t> blocked(rows * cols, 0);
  auto r = rotornav::astar(blocked.data(), rows, cols, 0, 0, rows - 1, cols - 1, 1);
  check(r.found, "astar found a path", r.found, 1, 0);
  near("astar length", r.length, 19 * std::sqrt(2.0) + 10, 1e-9);
  // A wall down column 15 but for the last row: the way runs round its end, and with no corner
  // cutting it must step straight through (19, 14), (19, 15), (19, 16): 14 diagonals and 5
  // straight steps down to (19, 14), 2 across, 13 diagonals and 6 straight up to (0, 29).
  for (int row = 0; row < rows - 1; ++row) blocked[row * cols + 15] = 1;
  r = rotornav::astar(blocked.data(), rows, cols, 0, 0, 0, cols - 1, 1);
  check(r.found, "astar found the way round", r.found, 1, 0);
  near("astar length round the wall", r.length, 27 * std::sqrt(2.0) + 13, 1e-9);
}

void test_a_scan_matches_the_pose_it_was_cast_from() {
  const int n = 1081;
  const double angle_min = -135.0 * M_PI / 180.0, increment = 0.25 * M_PI / 180.0;
  auto walls = room();
  // The map: one noiseless scan at the first pose, in 10 mm cells.
  rotornav::HitGrid grid(0.01);
  auto first = scan(walls, 2.0, 3.0, 0.1, n, angle_min, increment);
  grid.integrate(2.0, 3.0, 0.1, angle_min, increment, first.data(), n, 0.1, 30.0);
  // The second scan, 6 cm and 1.1 deg on, matched from the first pose (Algorithm 1 with one re-cast).
  const double tx = 2.05, ty = 2.97, tpsi = 0.1 + 1.1 * M_PI / 180.0;
  auto second = scan(walls, tx, ty, tpsi, n, angle_min, increment);
  rotornav::MatchSettings s;  // every value set here, as rotornav's Python settings set them
  s.step_xy_m = 0.05, s.step_psi_rad = 1.0 * M_PI / 180.0, s.max_step_xy_m = 0.4, s.max_step_psi_rad = 6.0 * M_PI / 180.0;
  s.tol_xy_m = 0.0005, s.tol_psi_rad = 0.01 * M_PI / 180.0, s.grow = 2.0, s.shrink = 0.5, s.max_evaluations = 400;
  s.sigma_m = 0.01, s.sigma_rel = 0.015, s.gate = 3.0, s.jump_m = 0.1, s.norm = 1, s.first_stride = 2, s.min_points = 20;
  s.threshold = 1, s.max_range_m = 30.0, s.recasts = 1, s.recast_xy_m = 0.002, s.recast_psi_rad = 0.03 * M_PI / 180.0;
  auto m = rotornav::match_scan(grid, nullptr, second.data(), n, angle_min, increment, 0.1, 30.0, 2.0, 3.0, 0.1, s);
  // Noiseless scans in 10 mm cells: the match lands within half a cell and 0.1 deg.
  near("match x", m.x, tx, 0.005);
  near("match y", m.y, ty, 0.005);
  near("match heading", m.psi, tpsi, 0.1 * M_PI / 180.0);
  check(m.points > 500, "common points", m.points, 500, 0);
}

}  // namespace

int main() {
  test_ray_casts_meet_the_walls_where_geometry_puts_them();
  test_astar_finds_the_octile_length_on_an_open_raster();
  test_a_scan_matches_the_pose_it_was_cast_from();
  if (failures == 0) std::printf("rotornav_core: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
