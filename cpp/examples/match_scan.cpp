// The smallest C++ user of rotornav's core: map a room from one laser scan, then match a
// second scan, taken 6 cm and 1 deg further on, against that map (the paper's Algorithm 1
// with one re-cast). Prints the estimate; exits 1 if it is more than 1 cm off.
#include <cmath>
#include <cstdio>
#include <vector>

#include "rotornav/grid.hpp"
#include "rotornav/match.hpp"
#include "rotornav/raycast.hpp"

int main() {
  // The room: four walls, 8 x 6 m. A Hokuyo-like scan: 1081 beams over 270 deg.
  rotornav::SegmentIndex walls({{0, 0, 8, 0}, {8, 0, 8, 6}, {8, 6, 0, 6}, {0, 6, 0, 0}});
  const int n = 1081;
  const double angle_min = -135.0 * M_PI / 180.0, increment = 0.25 * M_PI / 180.0;
  auto scan_at = [&](double x, double y, double psi) {
    std::vector<double> angles(n), ranges(n);
    for (int i = 0; i < n; ++i) angles[i] = psi + angle_min + i * increment;
    walls.cast_many(x, y, angles.data(), n, 30.0, ranges.data());
    return ranges;
  };

  // The map: hit counts in 10 mm cells from a scan at the known start pose.
  rotornav::HitGrid grid(0.01);
  auto first = scan_at(2.0, 3.0, 0.0);
  grid.integrate(2.0, 3.0, 0.0, angle_min, increment, first.data(), n, 0.1, 30.0);

  // The settings: the struct holds no defaults; these are the values `rotornav config` prints
  // for slam.matcher (degrees as radians), the coarse start and the prior left off.
  rotornav::MatchSettings s;
  s.step_xy_m = 0.05, s.step_psi_rad = 1.0 * M_PI / 180.0, s.max_step_xy_m = 0.4, s.max_step_psi_rad = 6.0 * M_PI / 180.0;
  s.tol_xy_m = 0.0005, s.tol_psi_rad = 0.01 * M_PI / 180.0, s.grow = 2.0, s.shrink = 0.5, s.max_evaluations = 400;
  s.sigma_m = 0.01, s.sigma_rel = 0.015, s.gate = 3.0, s.jump_m = 0.1, s.norm = 1, s.first_stride = 2, s.min_points = 20;
  s.threshold = 1, s.max_range_m = 30.0, s.recasts = 1, s.recast_xy_m = 0.002, s.recast_psi_rad = 0.03 * M_PI / 180.0;

  // The second scan, matched from the start pose as the guess.
  const double tx = 2.06, ty = 3.0, tpsi = 1.0 * M_PI / 180.0;
  auto second = scan_at(tx, ty, tpsi);
  auto m = rotornav::match_scan(grid, nullptr, second.data(), n, angle_min, increment, 0.1, 30.0, 2.0, 3.0, 0.0, s);
  const double off_m = std::hypot(m.x - tx, m.y - ty);
  std::printf("estimate x %.4f m, y %.4f m, heading %.3f deg (truth %.2f, %.2f, %.2f); %d points, %.2f mm off\n",
              m.x, m.y, m.psi * 180.0 / M_PI, tx, ty, tpsi * 180.0 / M_PI, m.points, 1000.0 * off_m);
  return off_m <= 0.01 ? 0 : 1;
}
