// Small ray helpers shared by the topics that walk rays through grids.
#pragma once

#include <algorithm>

namespace rotornav {

// Clips the ray o + t d, t in [t0, t1], to the box [lo_x, hi_x] x [lo_y, hi_y] (slab
// method). Returns false when the ray misses the box; otherwise narrows t0 and t1.
inline bool clip_ray_to_box(double ox, double oy, double dx, double dy, double lo_x, double lo_y,
                            double hi_x, double hi_y, double& t0, double& t1) {
  const double lo[2] = {lo_x, lo_y}, hi[2] = {hi_x, hi_y};
  const double o[2] = {ox, oy}, d[2] = {dx, dy};
  for (int a = 0; a < 2; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
    } else {
      double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
  }
  return t0 <= t1;
}

}  // namespace rotornav
