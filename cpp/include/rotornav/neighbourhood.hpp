// The neighbourhoods of a scan's returns along the scan itself: for each valid beam, the
// returns of its surface within about a window across the beams, and their scatter with the
// range noise's share taken out (errors in variables). The surface evidence sums them into
// blocks; the hit grid takes each return's surface normal from them, to tell a wall's faces
// apart.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rotornav {

struct Neighbourhood {
  double n = 0.0;                          // returns in it; 0 for an invalid beam
  double ex = 0.0, ey = 0.0;               // the beam's unit vector (global axes): the sensor's callers reuse it
  double px = 0.0, py = 0.0;               // the beam's own return from the sensor, m (global axes)
  double cxx = 0.0, cxy = 0.0, cyy = 0.0;  // noise-free scatter about the returns' mean, summed (not averaged), m^2
};

// Beam i points at psi + angle_min + i * increment and is valid when finite and within
// [range_min, range_max]; noise_m + noise_rel * range is its range noise, one sigma. A
// neighbourhood spans about window_m across the beams (2 to 32 beams either side) and ends
// where two consecutive ranges part by more than 5 cm and 5 sigmas (a jamb and the wall
// behind it are two surfaces). Neighbourhoods of fewer than 5 returns have n < 5 and no
// scatter.
std::vector<Neighbourhood> scan_neighbourhoods(double psi, double angle_min, double increment, const double* ranges,
                                               std::size_t n, double range_min, double range_max, double noise_m,
                                               double noise_rel, double window_m);

// The unit eigenvector of the smaller eigenvalue of the symmetric scatter [[txx, txy], [txy,
// tyy]] (a straight surface's normal, either sign) in (nx, ny), and the eigenvalues' ratio
// max(0, smaller) / larger in ratio. False, with nothing written, when the larger eigenvalue
// is not positive (no direction to read).
bool scatter_normal(double txx, double txy, double tyy, double& nx, double& ny, double& ratio);

// The normal of beam i's surface turned to face the sensor, in (fx, fy): from its
// neighbourhood's scatter where that reads a direction, else the beam's reverse (a surface
// met head-on). (ex, ey) is the beam's unit direction.
void facing_normal(const Neighbourhood& h, double ex, double ey, double& fx, double& fy);

// Sides of a surface. A cell or block keeps an axis, the first facing normal it met, as a code
// 1..255 (the direction mod pi in equal steps; 0: none yet); a facing normal is on side 0
// when it points along the axis, side 1 when against.
std::uint8_t axis_code(double fx, double fy);
void axis_of(std::uint8_t code, double& ax, double& ay);
inline int side_of(std::uint8_t code, double fx, double fy) {
  double ax, ay;
  axis_of(code, ax, ay);
  return ax * fx + ay * fy >= 0.0 ? 0 : 1;
}
// A mean surface normal (ux, uy), of either sign, turned to the side of axis code.
inline void turn_to_axis(std::uint8_t code, double& ux, double& uy) {
  double ax, ay;
  axis_of(code, ax, ay);
  if (ux * ax + uy * ay < 0.0) ux = -ux, uy = -uy;
}
// The side that a ray along (dx, dy) meets about a normal (ux, uy) already turned to its axis:
// the side of (-dx, -dy).
inline int side_met(double ux, double uy, double dx, double dy) { return -(ux * dx + uy * dy) >= 0.0 ? 0 : 1; }
// The side that a ray along (dx, dy) meets at a place of axis code whose mean surface normal
// (either sign) is (ux, uy).
inline int ray_side(std::uint8_t code, double ux, double uy, double dx, double dy) {
  turn_to_axis(code, ux, uy);
  return side_met(ux, uy, dx, dy);
}

}  // namespace rotornav
