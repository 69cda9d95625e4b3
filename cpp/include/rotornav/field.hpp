// The paper's potential field (its equations 1 and 2) on the hit grid, the particle that
// flies through it, and the fine line-of-sight check for a disc.
#pragma once

#include <cstdint>
#include <vector>

#include "rotornav/grid.hpp"

namespace rotornav {

// Every value comes from the caller (rotornav's Python settings): the zeros are no defaults.
struct FieldSettings {
  double goal_intensity = 0;  // I_goal: the attraction's magnitude, N (fictitious)
  double obstacle_intensity = 0;  // I_obst: repulsion per hit and metre of wall at 1 m, N
  double radius_m = 0;  // cells farther than this push nothing
  double half_angle_rad = 0;  // only cells within +-60 deg of the heading push
  double hit_cap = 0;  // a cell's hit count weighs at most this much
  std::uint16_t threshold = 0;  // hits that make a cell an obstacle
  // The particle.
  double mass_kg = 0;  // fictitious mass
  double max_speed_mps = 0;
  double min_turn_radius_m = 0;  // curvature never above 1 / this
  double dt_s = 0;
  double goal_tolerance_m = 0;  // the path ends this close to the goal
  int max_steps = 0;
};

// Resultant force (fx, fy) at (x, y) for heading psi and goal (gx, gy): attraction
// I_goal (x_goal - x) / d_goal plus, for each obstacle cell i within the radius and the
// heading's cone, -I_obst * min(H_i, hit_cap) * cell_m * (x_i - x) / d_i^2.
void field_force(const HitGrid& grid, double x, double y, double psi, double gx, double gy,
                 const FieldSettings& s, double* fx, double* fy);

struct FieldPath {
  std::vector<double> xs, ys, psis, speeds;  // one entry per step, the start included
  bool reached = false;                      // ended within goal_tolerance_m of the goal
};

// Flies the particle from (x, y, psi) at speed v0 through the field to (gx, gy): the
// tangential force changes the speed (up to max_speed_mps), the normal force turns it,
// with the turn rate limited to speed / min_turn_radius_m.
FieldPath field_path(const HitGrid& grid, double x, double y, double psi, double v0, double gx,
                     double gy, const FieldSettings& s);

// True when no cell at or over threshold lies within radius_m of the segment
// (x0, y0)-(x1, y1): a disc of that radius can slide along it.
bool segment_clear(const HitGrid& grid, double x0, double y0, double x1, double y1, double radius_m,
                   std::uint16_t threshold);

}  // namespace rotornav
